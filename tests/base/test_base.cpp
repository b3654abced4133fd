// The shared wording and number grammar: what domain files, requests and flags may write.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "common/base/angles.hpp"
#include "common/base/numbers.hpp"
#include "common/base/text.hpp"

using namespace lsp;
using Catch::Contains;

TEST_CASE("numbers and multiples of pi are read with one grammar", "[base]") {
  CHECK(parse_number_text("0.25") == 0.25);
  CHECK(parse_number_text(" -1e-3 ") == -1e-3);
  // The results are the double nearest to the written multiple: kPi / 2 is exact in binary.
  CHECK(parse_number_text("pi") == kPi);
  CHECK(parse_number_text("pi/2") == kPi / 2);
  CHECK(parse_number_text("-3pi/4") == -3 * kPi / 4);
  CHECK(parse_number_text("2*pi") == 2 * kPi);
  CHECK(parse_number_text("+0.5pi") == 0.5 * kPi);
  for (const char* bad : {"pie", "tau", "pi/0", "pi/", "2**pi", "", "1e999", "nan", "pi2"})
    CHECK_THROWS_WITH(parse_number_text(bad), Contains("cannot read '" + std::string(bad) + "'"));

  CHECK(parse_number_json(0.25, "f") == 0.25);
  CHECK(parse_number_json("-pi/2", "f") == -kPi / 2);
  CHECK_THROWS_WITH(parse_number_json("tau", "scene.x"), Contains("scene.x: cannot read 'tau'"));
  CHECK_THROWS_WITH(parse_number_json(nlohmann::json::array(), "scene.x"), Contains("scene.x: expected a number"));
  CHECK_THROWS_WITH(parse_number_json(std::numeric_limits<double>::infinity(), "g"), Contains("g: must be finite"));
}

TEST_CASE("lists and limits read the same everywhere", "[base]") {
  CHECK(join({}) == "");
  CHECK(join({}, ", ", "(none)") == "(none)");
  CHECK(join({"a"}) == "a");
  CHECK(join({"a", "b", "c"}) == "a, b, c");
  CHECK(join({"a", "b"}, " ") == "a b");

  CHECK(number_text(0.1) == "0.1");
  CHECK(number_text(1e7) == "10000000");
  CHECK(number_text(-0.25) == "-0.25");
  CHECK(number_text(1e20) == "1e+20");
  CHECK(std::stod(number_text(kPi)) == kPi);  // shortest text that reads back as the same double
  CHECK(outside_message("cem-md.population", 1, 2, 1e7) == "cem-md.population: 1 is outside [2, 10000000]");
  CHECK(outside_message("eps", 0, 0, 1, true) == "eps: 0 is outside (0, 1]");

  CHECK(inside(0.0, 0.0, 1.0));
  CHECK_FALSE(inside(0.0, 0.0, 1.0, true));
  CHECK_FALSE(inside(1.0, 0.0, 1.0, false, true));
  CHECK_FALSE(inside(std::nan(""), -1e300, 1e300));
  CHECK_NOTHROW(check_range("x", 0.5, 0, 1));
  CHECK_THROWS_WITH(check_range("x", 2, 0, 1), "x: 2 is outside [0, 1]");
  CHECK(unknown_message("optimizer", "adam", {"cem-md", "shooting", "ttgo"}) == "optimizer: unknown 'adam'; allowed: cem-md, shooting, ttgo");
}
