#include <cmath>
#include <fstream>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "common/base/angles.hpp"
#include "common/domain/scene.hpp"

using namespace lsp;

TEST_CASE("a scene takes the file's values over the one set of defaults", "[domain]") {
  const domain::Scene d = domain::parse_scene(nlohmann::json::object(), "g.json");
  CHECK_FALSE(d.has_wall);
  CHECK_FALSE(d.has_edge);
  CHECK_FALSE(d.has_reach);
  CHECK(d.object_size == Eigen::Vector3d(0.12, 0.12, 0.12));

  const domain::Scene s = domain::parse_scene(
      nlohmann::json::parse(R"({"table_x": [0.2, 0.8], "wall_y": 0.3, "reach": 0.7, "side_pitch": "pi/2", "object_size": [0.1, 0.2, 0.3]})"),
      "g.json");
  CHECK(s.table_x_lo == 0.2);
  CHECK(s.table_x_hi == 0.8);
  CHECK(s.table_y_lo == d.table_y_lo);
  CHECK(s.has_wall);
  CHECK(s.wall_y == 0.3);
  CHECK(s.has_reach);
  CHECK(s.reach == 0.7);
  CHECK(s.side_pitch == kPi / 2);
  CHECK(s.object_size == Eigen::Vector3d(0.1, 0.2, 0.3));

  for (const char* name : {"npm", "ppm", "pm"}) {
    std::ifstream in(std::string(LSP_DOMAINS_DIR) + "/" + name + "/geometry.json");
    const nlohmann::json g = nlohmann::json::parse(in);
    CHECK_NOTHROW(domain::parse_scene(g["scene"], name));
  }
}

TEST_CASE("a bad scene is refused naming the file and the field", "[domain]") {
  const auto bad = [](const char* text) { return domain::parse_scene(nlohmann::json::parse(text), "g.json"); };
  REQUIRE_THROWS_WITH(bad(R"({"table_z": 0, "colour": 1})"), Catch::Contains("g.json") && Catch::Contains("scene.colour"));
  REQUIRE_THROWS_WITH(bad(R"({"table_x": [0.8, 0.2]})"), Catch::Contains("scene.table_x") && Catch::Contains("lo < hi"));
  REQUIRE_THROWS_WITH(bad(R"({"object_size": [0.1, 0, 0.1]})"), Catch::Contains("scene.object_size") && Catch::Contains("> 0"));
  REQUIRE_THROWS_WITH(bad(R"({"reach": -1})"), Catch::Contains("scene.reach"));
  REQUIRE_THROWS_WITH(bad(R"({"wall_y": "west"})"), Catch::Contains("scene.wall_y"));
  REQUIRE_THROWS_WITH(bad(R"([1, 2])"), Catch::Contains("scene") && Catch::Contains("object"));
}
