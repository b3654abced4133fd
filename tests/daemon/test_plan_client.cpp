// lsp-plan plan / verify: flags -> request, the human formatter and the SVG writer on fixed results
// (real planner output for the paper's NPM and PM scenarios, rounded), and, when lsp-train is built,
// the real client against a real daemon with a tiny trained store.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "common/base/angles.hpp"
#include "daemon_harness.hpp"
#include "planner/client/plan_args.hpp"
#include "planner/client/plan_format.hpp"
#include "planner/client/plan_svg.hpp"

using namespace lsp::planner;
using lsp::kPi;
using nlohmann::json;
using Catch::Matchers::Contains;

namespace {


json geometry_of(const std::string& domain) {
  std::ifstream in(std::string(LSP_DOMAINS_DIR) + "/" + domain + "/geometry.json");
  REQUIRE(in);
  return json::parse(in);
}

// NPM, target: the box turned onto its side (roll pi/2) at (0.5, 0.2), Fig. 2a; the two paper skeletons.
const char* kNpmResult = R"({"solutions": [
 {"actions": ["push_wall", "pivot", "pull_center"], "final_error": 1.7e-05, "objective": -0.382748,
  "skeleton": ["push_wall", "pivot", "pull_center"],
  "subgoals": [{"end_effector": [0.493626, 0.225, 0.04, 0.0, 0.0, 0.0], "object": [0.493626, 0.29, 0.04, 0.0, 0.0, 0.0]},
               {"end_effector": [0.493626, 0.31, 0.12, 0.0, 0.0, 0.0], "object": [0.493626, 0.31, 0.06, 1.570796, 0.0, 0.0]},
               {"end_effector": [0.499991, 0.200003, 0.12, 0.0, 0.0, -1.3e-05], "object": [0.499991, 0.200003, 0.06, 1.570796, 0.0, -1.3e-05]}],
  "values": [-0.067482, -0.286742, -0.026873], "verified": true, "violation": 0.0,
  "z": [0.493626, 0.0, 1.570796, 0.499991, 0.200003, -1.3e-05]},
 {"actions": ["pull_wall", "pivot", "pull_center"], "final_error": 1.9e-05, "objective": -0.393922,
  "skeleton": ["pull_wall", "pivot", "pull_center"],
  "subgoals": [{"end_effector": [0.501451, 0.29, 0.08, 0.0, 0.0, 0.0], "object": [0.501451, 0.29, 0.04, 0.0, 0.0, 0.0]},
               {"end_effector": [0.501451, 0.31, 0.12, 0.0, 0.0, 0.0], "object": [0.501451, 0.31, 0.06, 1.570796, 0.0, 0.0]},
               {"end_effector": [0.499982, 0.199994, 0.12, 0.0, 0.0, 2e-06], "object": [0.499982, 0.199994, 0.06, 1.570796, 0.0, 2e-06]}],
  "values": [-0.078405, -0.286742, -0.026833], "verified": false, "violation": 0.0,
  "z": [0.501451, 0.0, 1.570796, 0.499982, 0.199994, 2e-06]}],
 "stats": {"approximation_ms": 0.0, "elapsed_ms": 218.86117, "first_solution_ms": 159.768963, "inference_ms": 0.0,
           "iterations": 3, "optimizer_calls": 2, "optimizer_ms": 218.67633, "screened": 4, "status": "solved"}})";
const char* kNpmRequest = R"({"domain": "npm", "target": {"object": [0.5, 0.2, 0.06, 1.5707963, 0, null]}})";

// PM, target: the block in the hand at (0.45, 0.1, 0.2), Fig. 2c: pick-place-pull-place-pick.
const char* kPmResult = R"({"solutions": [
 {"actions": ["pick_tool", "place_toolmove", "pull_tool", "place_tool", "pick_object"], "final_error": 3e-05, "objective": -0.477082,
  "skeleton": ["pick_tool", "place_toolmove", "pull_tool", "place_tool", "pick_object"],
  "subgoals": [
   {"end_effector": [0.302164, -0.25, 0.02, 0.0, 0.0, 3.141593], "object": [0.9, 0.1, 0.025, 0.0, 0.0, 0.0], "tool": [0.6, -0.25, 3.141593]},
   {"end_effector": [0.634342, 0.08008, 0.02, 0.0, 0.0, -2.781362], "object": [0.9, 0.1, 0.025, 0.0, 0.0, 0.0], "tool": [0.913062, 0.185064, -2.781362]},
   {"end_effector": [0.416455, -0.001991, 0.02, 0.0, 0.0, -2.781362], "object": [0.682112, 0.017929, 0.025, 0.0, 0.0, 0.0], "tool": [0.695174, 0.102993, -2.781362]},
   {"end_effector": [0.416455, -0.001991, 0.12, 0.0, 0.0, -2.781362], "object": [0.682112, 0.017929, 0.025, 0.0, 0.0, 0.0], "tool": [0.695174, 0.102993, -2.781362]},
   {"end_effector": [0.450021, 0.100005, 0.225014, 0.0, 0.0, 1.6e-05], "object": [0.450021, 0.100005, 0.200014, 0.0, 0.0, 1.6e-05], "tool": [0.695174, 0.102993, -2.781362]}],
  "values": [-0.134653, -0.089928, -0.056901, -0.017033, -0.175541], "verified": null, "violation": 0.0,
  "z": [0.297836, 0.249573, 0.232832, 0.450021, 0.100005, 0.200014, 1.6e-05]}],
 "stats": {"elapsed_ms": 361.435117, "first_solution_ms": 361.420833, "iterations": 2, "optimizer_calls": 1, "screened": 4, "status": "solved"}})";
const char* kPmRequest = R"({"domain": "pm", "target": {"object": [0.45, 0.1, 0.2, 0, 0, 0]}})";

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// The tables of the human output: blocks of lines from a "  step" header to the next blank line.
std::vector<std::vector<std::string>> tables_of(const std::string& text) {
  std::vector<std::vector<std::string>> tables;
  bool in = false;
  for (const auto& l : lines_of(text)) {
    if (l.rfind("  step", 0) == 0) tables.emplace_back(), in = true;
    else if (l.empty() || l[0] != ' ' || l.rfind("  objective", 0) == 0) in = false;
    if (in) tables.back().push_back(l);
  }
  return tables;
}

// Column `header` of a table: its cells, read from the header's character span (right-aligned columns
// end where their header ends). Checks that every row has a space on both sides of the span.
std::vector<std::string> column(const std::vector<std::string>& table, const std::string& header) {
  const std::size_t begin = table[0].find(header);
  REQUIRE(begin != std::string::npos);
  const std::size_t end = begin + header.size();
  std::vector<std::string> cells;
  for (std::size_t r = 1; r < table.size(); ++r) {
    const std::string& row = table[r];
    REQUIRE(row.size() >= end);
    CHECK((end == row.size() || row[end] == ' '));
    std::string cell = row.substr(begin, end - begin);
    cell.erase(0, cell.find_first_not_of(' '));
    CHECK(!cell.empty());
    CHECK(row[end - 1] != ' ');  // right-aligned: the cell ends under the header's last character
    cells.push_back(cell);
  }
  return cells;
}

// ---- a tiny XML checker: enough to tell that the SVG is well formed and to read its elements --------

struct Element {
  std::string name;
  std::map<std::string, std::string> attrs;
};

// Parses `xml` (declaration, elements, attributes in double quotes, text without '<'); fails the test
// on any structural error. Returns the elements in document order.
std::vector<Element> parse_xml(const std::string& xml) {
  std::vector<Element> elements;
  std::vector<std::string> open;
  std::size_t i = 0;
  const auto name_char = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == ':'; };
  if (xml.rfind("<?xml", 0) == 0) i = xml.find("?>") + 2;
  bool root_seen = false;
  while (i < xml.size()) {
    if (xml[i] != '<') {
      const std::size_t next = xml.find('<', i);
      const std::string text = xml.substr(i, next == std::string::npos ? std::string::npos : next - i);
      if (open.empty()) REQUIRE(text.find_first_not_of(" \n") == std::string::npos);  // nothing outside the root
      // Entities in text are the five XML ones.
      for (std::size_t a = text.find('&'); a != std::string::npos; a = text.find('&', a + 1)) {
        const std::string rest = text.substr(a, 6);
        REQUIRE((rest.rfind("&amp;", 0) == 0 || rest.rfind("&lt;", 0) == 0 || rest.rfind("&gt;", 0) == 0 ||
                 rest.rfind("&quot;", 0) == 0 || rest.rfind("&apos;", 0) == 0));
      }
      if (next == std::string::npos) break;
      i = next;
      continue;
    }
    if (xml.compare(i, 2, "</") == 0) {
      std::size_t j = i + 2;
      while (j < xml.size() && name_char(xml[j])) ++j;
      const std::string name = xml.substr(i + 2, j - i - 2);
      REQUIRE(!open.empty());
      REQUIRE(open.back() == name);
      open.pop_back();
      REQUIRE(xml[j] == '>');
      i = j + 1;
      continue;
    }
    Element e;
    std::size_t j = i + 1;
    while (j < xml.size() && name_char(xml[j])) ++j;
    e.name = xml.substr(i + 1, j - i - 1);
    REQUIRE(!e.name.empty());
    if (open.empty()) {
      REQUIRE_FALSE(root_seen);  // one root
      root_seen = true;
    }
    for (;;) {
      while (j < xml.size() && xml[j] == ' ') ++j;
      REQUIRE(j < xml.size());
      if (xml[j] == '>' || xml.compare(j, 2, "/>") == 0) break;
      std::size_t k = j;
      while (k < xml.size() && name_char(xml[k])) ++k;
      const std::string attr = xml.substr(j, k - j);
      REQUIRE(!attr.empty());
      REQUIRE(xml.compare(k, 2, "=\"") == 0);
      const std::size_t close = xml.find('"', k + 2);
      REQUIRE(close != std::string::npos);
      const std::string value = xml.substr(k + 2, close - k - 2);
      REQUIRE(value.find('<') == std::string::npos);
      REQUIRE(e.attrs.count(attr) == 0);  // no duplicate attribute
      e.attrs[attr] = value;
      j = close + 1;
    }
    const bool self_closing = xml[j] == '/';
    if (!self_closing) open.push_back(e.name);
    elements.push_back(e);
    i = j + (self_closing ? 2 : 1);
  }
  REQUIRE(open.empty());
  REQUIRE(root_seen);
  return elements;
}

std::vector<std::pair<double, double>> point_list(const std::string& s) {
  std::vector<std::pair<double, double>> out;
  std::istringstream in(s);
  for (std::string pair; in >> pair;) {
    const auto comma = pair.find(',');
    REQUIRE(comma != std::string::npos);
    out.emplace_back(std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1)));
  }
  return out;
}

// Every coordinate of every element (x, y, x1..y2, cx, cy, points) lies inside the root's viewBox.
void check_inside_viewbox(const std::vector<Element>& elements) {
  REQUIRE(elements.front().name == "svg");
  std::istringstream vb(elements.front().attrs.at("viewBox"));
  double x0, y0, w, h;
  vb >> x0 >> y0 >> w >> h;
  REQUIRE(w > 0);
  REQUIRE(h > 0);
  const auto inside_x = [&](double v) { return v >= x0 && v <= x0 + w; };
  const auto inside_y = [&](double v) { return v >= y0 && v <= y0 + h; };
  int checked = 0;
  for (const auto& e : elements) {
    for (const char* a : {"x", "x1", "x2", "cx"})
      if (e.attrs.count(a)) {
        CHECK(inside_x(std::stod(e.attrs.at(a))));
        ++checked;
      }
    for (const char* a : {"y", "y1", "y2", "cy"})
      if (e.attrs.count(a)) {
        CHECK(inside_y(std::stod(e.attrs.at(a))));
        ++checked;
      }
    if (e.attrs.count("points"))
      for (const auto& [px, py] : point_list(e.attrs.at("points"))) {
        CHECK(inside_x(px));
        CHECK(inside_y(py));
        ++checked;
      }
  }
  CHECK(checked > 50);
}

std::vector<const Element*> with_class(const std::vector<Element>& elements, const std::string& cls, const std::string& solution) {
  std::vector<const Element*> out;
  for (const auto& e : elements)
    if (e.attrs.count("class") && e.attrs.at("class") == cls && e.attrs.count("data-solution") && e.attrs.at("data-solution") == solution)
      out.push_back(&e);
  return out;
}

std::set<std::string> steps_of(const std::vector<const Element*>& es) {
  std::set<std::string> s;
  for (const auto* e : es) s.insert(e->attrs.at("data-step"));
  return s;
}

double distance(const std::pair<double, double>& a, const std::pair<double, double>& b) {
  return std::hypot(a.first - b.first, a.second - b.second);
}

}  // namespace

TEST_CASE("plan flags become the planner's request; bad flags are named", "[plan_client]") {
  PlanArgs a;
  a.domain = "npm";
  a.target = "0.5, 0.2, 0.06, pi/2, 0, _";
  a.solutions = 3;
  a.seed = 7;
  a.optimizer = "ttgo";
  const json r = plan_request(a);
  CHECK(r.at("domain") == "npm");
  CHECK(r.at("target").at("object").size() == 6);
  CHECK(r["target"]["object"][3].get<double>() == Approx(kPi / 2).epsilon(1e-15));
  CHECK(r["target"]["object"][5].is_null());
  CHECK(r.at("solutions") == 3);
  CHECK(r.at("seed") == 7);
  CHECK(r.at("optimizer") == "ttgo");
  CHECK_FALSE(r.contains("initial"));
  CHECK_FALSE(r.contains("verify"));

  PlanArgs bad = a;
  bad.target = "0.5,0.2";
  CHECK_THROWS_WITH(plan_request(bad), Contains("--target: expected 6 comma-separated numbers x,y,z,roll,pitch,yaw") && Contains("'0.5,0.2'"));
  bad.target = "_,_,_,_,_,_";
  CHECK_THROWS_WITH(plan_request(bad), Contains("--target: scores nothing"));
  bad = a;
  bad.initial = "0.5,0,0.04,0,0,_";  // the initial configuration has no unscored entries
  CHECK_THROWS_WITH(plan_request(bad), Contains("--initial: expected 6 comma-separated numbers"));
  bad = a;
  bad.optimizer = "adam";
  CHECK_THROWS_WITH(plan_request(bad), Contains("--optimizer: expected cem-md, shooting or ttgo, got 'adam'"));
  bad = a;
  bad.solutions = 0;
  CHECK_THROWS_WITH(plan_request(bad), Contains("--solutions: expected an integer in [1, 100], got 0"));
  bad = a;
  bad.target.clear();
  CHECK_THROWS_WITH(plan_request(bad), Contains("--target: required"));

  // The initial configuration: the domain's, with the parts the request gives; "pi" strings resolved.
  const json pm = geometry_of("pm");
  const json init = initial_configuration(pm, json{{"initial", {{"object", {0.8, 0.0, 0.025, 0, 0, 0}}}}});
  CHECK(init.at("object")[0] == 0.8);
  CHECK(init.at("tool")[2].get<double>() == Approx(kPi).epsilon(1e-15));  // geometry.json writes "pi"
  CHECK(skill_of(pm, "pull_tool") == "pull");
  CHECK(skill_of(pm, "nope") == "?");
}

TEST_CASE("the human output shows every solution as a numbered skeleton in aligned columns", "[plan_client]") {
  std::ostringstream out;
  print_plan(out, json::parse(kNpmRequest), json::parse(kNpmResult), geometry_of("npm"));
  const std::string text = out.str();
  CHECK_THAT(text, Contains("npm: 2 solutions in 218.9 ms (solved"));
  CHECK_THAT(text, Contains("solution 1: push_wall -> pivot -> pull_center"));
  CHECK_THAT(text, Contains("solution 2: pull_wall -> pivot -> pull_center"));
  CHECK_THAT(text, Contains("objective -0.3827"));
  CHECK_THAT(text, Contains("verified yes"));
  CHECK_THAT(text, Contains("verified no"));

  const auto tables = tables_of(text);
  REQUIRE(tables.size() == 2);
  for (const auto& t : tables) {
    REQUIRE(t.size() == 1 + 1 + 3 + 1);  // header, start, three steps, target
    CHECK(column(t, "step") == std::vector<std::string>{"0", "1", "2", "3", "T"});
    const auto y = column(t, "y [m]");
    CHECK(y[0] == "0.000");  // the domain's initial box at (0.5, 0)
    CHECK(y[2] == "0.310");  // standing against the wall: 0.35 - 0.04
    CHECK(y[4] == "0.200");
    const auto roll = column(t, "roll [deg]");
    CHECK(roll[2] == "90.0");  // pivoted by pi/2
    CHECK(column(t, "yaw [deg]")[0] == "17.2");  // 0.3 rad
    CHECK(column(t, "yaw [deg]")[4] == "_");     // not scored
    CHECK(column(t, "value V_k")[2] == "-0.2867");
    // The skill of each step, from the geometry's operators.
    CHECK((t[2].find("push_wall    push") != std::string::npos || t[2].find("pull_wall    pull") != std::string::npos));
    CHECK(t[3].find("pivot") != std::string::npos);
  }

  // PM has a tool: its pose gets columns too.
  std::ostringstream pm;
  print_plan(pm, json::parse(kPmRequest), json::parse(kPmResult), geometry_of("pm"));
  const auto pm_tables = tables_of(pm.str());
  REQUIRE(pm_tables.size() == 1);
  CHECK(column(pm_tables[0], "tool yaw [deg]")[0] == "180.0");
  CHECK(column(pm_tables[0], "tool x [m]")[2] == "0.913");
  CHECK(column(pm_tables[0], "z [m]")[5] == "0.200");

  // No solution: said so; a result without solutions is an error naming the field.
  std::ostringstream none;
  print_plan(none, json::parse(kNpmRequest), json{{"solutions", json::array()}, {"stats", {{"status", "timeout"}}}}, geometry_of("npm"));
  CHECK_THAT(none.str(), Contains("npm: 0 solutions") && Contains("no solution reached the target"));
  CHECK_THROWS_WITH(print_plan(none, json::parse(kNpmRequest), json::object(), json()), Contains("result: missing 'solutions'"));
  json broken = json::parse(kNpmResult);
  broken["solutions"][1]["objective"] = "high";
  CHECK_THROWS_WITH(print_plan(none, json::parse(kNpmRequest), broken, json()), Contains("result.solutions[1].objective: expected a number"));

  std::ostringstream v;
  print_verification(v, "npm solution 1",
                     json::parse(R"({"final_error": 0.00365, "planned_final_error": 1.7e-05, "verified": false, "steps": [
                       {"action": "push_wall", "skill": "push", "success": false, "residual": 0.4173},
                       {"action": "pivot", "skill": "pivot", "success": true, "residual": 0.0},
                       {"action": "pull_center", "skill": "pull", "success": true, "residual": 0.00363}]})"));
  CHECK_THAT(v.str(), Contains("npm solution 1: verified no   executed final error 0.00365"));
  const auto vl = lines_of(v.str());
  REQUIRE(vl.size() == 5);
  CHECK(vl[2].find("push_wall") != std::string::npos);
  CHECK(vl[2].find(" no ") != std::string::npos);
  CHECK(vl[3].find(" yes ") != std::string::npos);
  CHECK(vl[1].size() == vl[2].size());  // right-aligned last column: every line as long as the header
}

TEST_CASE("the SVG is well formed, has one footprint per subgoal and stays inside its viewBox", "[plan_client]") {
  const json npm = geometry_of("npm");
  const json request = json::parse(kNpmRequest);
  const json result = json::parse(kNpmResult);
  const std::string svg = plan_svg(npm, initial_configuration(npm, request), request["target"], result, "npm <test> & title");
  const auto elements = parse_xml(svg);
  check_inside_viewbox(elements);
  CHECK_THAT(svg, Contains("npm &lt;test&gt; &amp; title"));
  for (const std::string sol : {"1", "2"}) {
    const auto top = with_class(elements, "footprint", sol);
    CHECK(top.size() == 1 + 3 + 1);  // start, one per subgoal, target
    CHECK(steps_of(top) == std::set<std::string>{"start", "1", "2", "3", "target"});
    // The pivot makes a side view with the same footprints.
    CHECK(steps_of(with_class(elements, "side-footprint", sol)) == std::set<std::string>{"start", "1", "2", "3", "target"});
  }
  // Footprint shapes follow the poses: the 0.12 x 0.12 box is a square seen from above until the
  // pivot stands it on its side (0.12 x 0.08). Corners are printed to 0.1 px, so each side length is
  // off by at most 0.1 px; sides are >= 0.08 m * scale >= 0.08 * 440 / 1 m ~ 35 px (the top view
  // fits the scene of at most ~1 m into 440 px), so ratios are good to 2 * 0.1 / 35 < 0.01.
  const auto top = with_class(elements, "footprint", "1");
  const auto sides = [](const Element* e) {
    const auto p = point_list(e->attrs.at("points"));
    REQUIRE(p.size() == 4);
    return std::make_pair(distance(p[0], p[1]), distance(p[1], p[2]));
  };
  for (const auto* e : top) {
    const auto [a, b] = sides(e);
    const std::string step = e->attrs.at("data-step");
    const double ratio = std::max(a, b) / std::min(a, b);
    if (step == "start" || step == "1") CHECK(ratio == Approx(1.0).margin(0.01));
    else CHECK(ratio == Approx(0.12 / 0.08).margin(0.01));
  }

  // PM: the hook is drawn at the start and after each step that moved it (place_toolmove, pull_tool);
  // the object footprints are still one per subgoal, and lifting makes a side view.
  const json pm = geometry_of("pm");
  const json pm_request = json::parse(kPmRequest);
  const auto pm_elements = parse_xml(plan_svg(pm, initial_configuration(pm, pm_request), pm_request["target"], json::parse(kPmResult), "pm"));
  check_inside_viewbox(pm_elements);
  CHECK(steps_of(with_class(pm_elements, "footprint", "1")) == std::set<std::string>{"start", "1", "2", "3", "4", "5", "target"});
  CHECK(with_class(pm_elements, "footprint", "1").size() == 7);
  CHECK(steps_of(with_class(pm_elements, "tool", "1")) == std::set<std::string>{"start", "2", "3"});
  CHECK(with_class(pm_elements, "side-footprint", "1").size() == 7);
  int reach = 0;
  for (const auto& e : pm_elements) reach += e.attrs.count("class") && e.attrs.at("class") == "reach";
  CHECK(reach == 1);

  // No solution: the scene, the start and the target, no steps.
  const auto empty = parse_xml(plan_svg(npm, initial_configuration(npm, request), request["target"], json{{"solutions", json::array()}}, "none"));
  check_inside_viewbox(empty);
  CHECK(steps_of(with_class(empty, "footprint", "1")) == std::set<std::string>{"start", "target"});

  CHECK_THROWS_WITH(plan_svg(json::object(), json::object(), json::object(), result, "x"), Contains("geometry: missing the 'scene'"));
  json bad = result;
  bad["solutions"][0]["subgoals"][1]["object"] = json::array({1, 2});
  CHECK_THROWS_WITH(plan_svg(npm, json::object(), request["target"], bad, "x"),
                    Contains("result.solutions[0].subgoals[1].object: expected an array of 6 numbers"));
}

TEST_CASE("lsp-plan plan and verify against a real daemon with a tiny trained store", "[plan_client][integration][slow]") {
  using namespace lsp::planner::test;
  TempDir dir;
  const std::string store = dir.file("store");
  {
    Child train({LSP_TRAIN_PATH, "train", "all", "--store", store, "--profile", "tiny", "--threads", "1"}, dir.file("train.out"),
                dir.file("train.err"));
    const auto rc = train.wait(std::chrono::minutes(10));
    INFO(read_file(dir.file("train.out")) + read_file(dir.file("train.err")));
    REQUIRE(rc == std::optional<int>(0));
  }
  Daemon d(dir, dir.file("d.sock"), {}, store, LSP_DOMAINS_DIR);
  REQUIRE(d.start());
  int counter = 0;
  const auto lsp_plan = [&](std::vector<std::string> args, std::string* out, std::string* err) {
    const std::string tag = std::to_string(++counter);
    std::vector<std::string> argv{LSP_PLAN_PATH};
    argv.insert(argv.end(), args.begin(), args.end());
    argv.insert(argv.end(), {"--socket", d.socket(), "--timeout-ms", "120000"});
    Child c(argv, dir.file("out" + tag), dir.file("err" + tag));
    const auto rc = c.wait(std::chrono::minutes(3));
    *out = read_file(dir.file("out" + tag));
    *err = read_file(dir.file("err" + tag));
    return rc ? *rc : -1000;
  };
  std::string out, err;
  const std::vector<std::string> npm{"--domain", "npm", "--target", "0.5,0.2,0.06,pi/2,0,0", "--solutions", "2", "--seed", "1"};

  std::vector<std::string> args{"plan"};
  args.insert(args.end(), npm.begin(), npm.end());
  args.insert(args.end(), {"--svg", dir.file("npm.svg")});
  const int rc = lsp_plan(args, &out, &err);
  INFO(out + err + d.log());
  REQUIRE(rc == 0);
  CHECK_THAT(out, Contains("solution 1: ") && Contains("pivot") && Contains("drawing: " + dir.file("npm.svg")));
  const auto svg = parse_xml(read_file(dir.file("npm.svg")));
  check_inside_viewbox(svg);
  CHECK(with_class(svg, "footprint", "1").size() >= 3);

  args[0] = "plan";
  args.resize(1 + npm.size());
  args.push_back("--json");
  REQUIRE(lsp_plan(args, &out, &err) == 0);
  const json plan = json::parse(out);  // the daemon's result, unchanged: nothing else on stdout
  REQUIRE(plan.at("solutions").size() >= 1);
  write_file(dir.file("plan.json"), out);

  // Verify the first solution read back from the file: per-step lines and the final error; exit 0 if
  // the rollouts reach the target, 5 if not (tiny policies may not).
  std::vector<std::string> verify{"verify"};
  verify.insert(verify.end(), npm.begin(), npm.end());
  verify.insert(verify.end(), {"--plan", dir.file("plan.json"), "--solution", "1"});
  const int vrc = lsp_plan(verify, &out, &err);
  CHECK((vrc == 0 || vrc == 5));
  CHECK_THAT(out, Contains("npm solution 1") && Contains("executed final error") && Contains(plan["solutions"][0]["actions"][0].get<std::string>()));

  // Execute in MuJoCo: the per-step table and the final error; exit 0 if reached, 5 if not (tiny
  // policies may not). The drawing is well formed, with the executed footprints and the hand path.
  std::vector<std::string> exec{"execute"};
  exec.insert(exec.end(), npm.begin(), npm.end());
  std::vector<std::string> exec_svg = exec;
  exec_svg.insert(exec_svg.end(), {"--svg", dir.file("exec.svg"), "--horizon", "8"});
  const int erc = lsp_plan(exec_svg, &out, &err);
  INFO(out + err);
  CHECK((erc == 0 || erc == 5));
  CHECK_THAT(out, Contains("executed in MuJoCo") && Contains("final error") && Contains("x real time") &&
                      Contains(plan["solutions"][0]["actions"][0].get<std::string>()));
  const auto esvg = parse_xml(read_file(dir.file("exec.svg")));
  check_inside_viewbox(esvg);
  const auto count_class = [&](const std::string& cls) {
    return std::count_if(esvg.begin(), esvg.end(), [&](const auto& e) { return e.attrs.count("class") && e.attrs.at("class") == cls; });
  };
  CHECK(count_class("footprint") >= 2);
  CHECK(count_class("side-footprint") >= 2);
  CHECK(count_class("hand-path") >= 2);
  // Perturbations are seeded: the same request gives the same execution, another seed another one.
  std::vector<std::string> noisy = exec;
  noisy.insert(noisy.end(), {"--observation-noise", "0.002", "--perturbation-seed", "3", "--horizon", "3", "--json"});
  CHECK((lsp_plan(noisy, &out, &err) == 0 || !out.empty()));
  const json first = json::parse(out);
  CHECK((lsp_plan(noisy, &out, &err) == 0 || !out.empty()));
  const json second = json::parse(out);
  CHECK(first.at("final_error") == second.at("final_error"));
  CHECK(first.at("samples") == second.at("samples"));
  // Bad input names the field; a deadline ends the request with the daemon's deadline error.
  std::vector<std::string> bad = exec;
  bad.insert(bad.end(), {"--push-force", "1e9,0,0"});
  CHECK(lsp_plan(bad, &out, &err) == 1);
  CHECK_THAT(err, Contains("disturbance.force"));
  bad = exec;
  bad.insert(bad.end(), {"--friction-scale", "-1"});
  CHECK(lsp_plan(bad, &out, &err) == 1);
  CHECK_THAT(err, Contains("friction_scale"));
  bad = exec;
  bad.insert(bad.end(), {"--deadline-ms", "30", "--horizon", "60"});
  CHECK(lsp_plan(bad, &out, &err) == 1);
  CHECK_THAT(err, Contains("deadline"));
  CHECK(lsp_plan({"scene", "--domain", "npm"}, &out, &err) == 0);
  CHECK_THAT(out, Contains("<mujoco model=\"lsp_npm\"") && Contains("name=\"wall\"") && Contains("name=\"object\""));
  CHECK(lsp_plan({"scene", "--domain", "nowhere"}, &out, &err) == 1);
  CHECK_THAT(err, Contains("nowhere"));

  // Input errors: one line naming the flag, exit 2; a domain the daemon lacks: its error, exit 1.
  CHECK(lsp_plan({"plan", "--domain", "npm", "--target", "0.5,0.2"}, &out, &err) == 2);
  CHECK_THAT(err, Contains("--target: expected 6 comma-separated numbers"));
  CHECK(std::count(err.begin(), err.end(), '\n') == 1);
  CHECK(lsp_plan({"plan", "--target", "0.5,0.2,0.06,0,0,0"}, &out, &err) == 2);
  CHECK_THAT(err, Contains("--domain"));
  CHECK(std::count(err.begin(), err.end(), '\n') == 1);
  CHECK(lsp_plan({"verify", "--domain", "npm", "--target", "0.5,0.2,0.06,0,0,0", "--plan", dir.file("plan.json"), "--solution", "99"},
                 &out, &err) == 2);
  CHECK_THAT(err, Contains("--solution: expected 1.."));
  CHECK(lsp_plan({"plan", "--domain", "nowhere", "--target", "0.5,0.2,0.06,0,0,0"}, &out, &err) == 1);
  CHECK_THAT(err, Contains("nowhere"));
  // Outside the workspace: the daemon names the entry.
  CHECK(lsp_plan({"plan", "--domain", "npm", "--target", "5,0.2,0.06,0,0,0"}, &out, &err) == 1);
  CHECK_THAT(err, Contains("target.object[0]"));
}
