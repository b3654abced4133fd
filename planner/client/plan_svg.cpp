#include "planner/client/plan_svg.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "common/base/numbers.hpp"
#include "common/domain/scene.hpp"
#include "planner/client/plan_args.hpp"
#include "planner/client/skill_colours.hpp"

namespace lsp::planner {

namespace {

using Vec2 = std::array<double, 2>;

// ---- reading the geometry and the result -------------------------------------------------------

// The drawing's view of geometry.json's scene (common/domain parses it): absent parts unset.
struct Scene {
  Vec2 table_x{0, 0}, table_y{0, 0};
  double table_z = 0.0;
  std::optional<double> wall_y, edge_x, reach;
  Vec2 base{0, 0};
  std::array<double, 3> size{0, 0, 0};
  bool has_tool = false;
  double hook_handle = 0.0, hook_bar = 0.0, hook_thickness = 0.0;
};

struct Config {
  std::array<double, 6> object{};
  std::array<double, 6> ee{};
  std::optional<std::array<double, 3>> tool;
};

struct Step {
  std::string action, skill;
  Config config;
};

double num(const nlohmann::json& j, const std::string& where) { return parse_number_json(j, where); }

template <std::size_t N>
std::array<double, N> fixed_array(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.size() != N)
    throw std::invalid_argument(where + ": expected an array of " + std::to_string(N) + " numbers, got " + j.dump());
  std::array<double, N> a{};
  for (std::size_t i = 0; i < N; ++i) a[i] = num(j[i], where + "[" + std::to_string(i) + "]");
  return a;
}

Scene read_scene(const nlohmann::json& g) {
  if (!g.is_object() || !g.contains("scene") || !g["scene"].is_object())
    throw std::invalid_argument("geometry: missing the 'scene' object (the daemon's domains reply carries geometry.json)");
  const domain::Scene s = domain::parse_scene(g["scene"], "geometry");
  Scene out;
  out.table_x = {s.table_x_lo, s.table_x_hi};
  out.table_y = {s.table_y_lo, s.table_y_hi};
  out.table_z = s.table_z;
  if (s.has_wall) out.wall_y = s.wall_y;
  if (s.has_edge) out.edge_x = s.edge_x;
  if (s.has_reach) out.reach = s.reach;
  out.base = {s.base_x, s.base_y};
  out.size = {s.object_size(0), s.object_size(1), s.object_size(2)};
  out.has_tool = g.value("has_tool", false);
  out.hook_handle = s.hook_handle, out.hook_bar = s.hook_bar, out.hook_thickness = s.hook_thickness;
  return out;
}

// `c` with the parts of `j` that are given; null entries keep the value of `c`.
Config overlay(Config c, const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) return c;
  const auto part = [&](const char* name, auto& dest, std::size_t n) {
    if (!j.contains(name) || j[name].is_null()) return;
    const auto& v = j[name];
    if (!v.is_array() || v.size() != n)
      throw std::invalid_argument(where + "." + name + ": expected an array of " + std::to_string(n) + " numbers, got " + v.dump());
    for (std::size_t i = 0; i < n; ++i)
      if (!v[i].is_null()) dest[i] = num(v[i], where + "." + name + "[" + std::to_string(i) + "]");
  };
  part("object", c.object, 6);
  part("end_effector", c.ee, 6);
  if (j.contains("tool") && !j["tool"].is_null()) {
    std::array<double, 3> t = c.tool.value_or(std::array<double, 3>{0, 0, 0});
    part("tool", t, 3);
    c.tool = t;
  }
  return c;
}

// ---- kinematics of the drawing ------------------------------------------------------------------

// R = Rz(yaw) Ry(pitch) Rx(roll), as the domain files define poses.
std::array<std::array<double, 3>, 3> rotation(double roll, double pitch, double yaw) {
  const double cr = std::cos(roll), sr = std::sin(roll), cp = std::cos(pitch), sp = std::sin(pitch), cy = std::cos(yaw),
               sy = std::sin(yaw);
  return {{{cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr},
           {sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr},
           {-sp, cp * sr, cp * cr}}};
}

// Andrew's monotone chain; the points of the hull counter-clockwise.
std::vector<Vec2> convex_hull(std::vector<Vec2> p) {
  std::sort(p.begin(), p.end());
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  const auto cross = [](const Vec2& o, const Vec2& a, const Vec2& b) {
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  };
  std::vector<Vec2> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 1e-15) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 1e-15) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

// The box's silhouette projected on world axes (a, b) (0 = x, 1 = y, 2 = z).
std::vector<Vec2> silhouette(const std::array<double, 6>& pose, const std::array<double, 3>& size, int a, int b) {
  const auto r = rotation(pose[3], pose[4], pose[5]);
  std::vector<Vec2> pts;
  for (int corner = 0; corner < 8; ++corner) {
    const double local[3] = {(corner & 1 ? 0.5 : -0.5) * size[0], (corner & 2 ? 0.5 : -0.5) * size[1], (corner & 4 ? 0.5 : -0.5) * size[2]};
    double w[3];
    for (int i = 0; i < 3; ++i) w[i] = pose[i] + r[i][0] * local[0] + r[i][1] * local[1] + r[i][2] * local[2];
    pts.push_back({w[a], w[b]});
  }
  return convex_hull(pts);
}

// The hook as a polyline: handle end, corner, bar end (the tool frame is the corner of the L).
std::vector<Vec2> hook_line(const std::array<double, 3>& t, const Scene& s) {
  const double c = std::cos(t[2]), sn = std::sin(t[2]);
  return {{t[0] + c * s.hook_handle, t[1] + sn * s.hook_handle}, {t[0], t[1]}, {t[0] - sn * s.hook_bar, t[1] + c * s.hook_bar}};
}

bool same_pose(const std::array<double, 6>& a, const std::array<double, 6>& b) {
  for (int i = 0; i < 3; ++i)
    if (std::abs(a[i] - b[i]) > 1e-3) return false;
  for (int i = 3; i < 6; ++i)
    if (std::abs(std::remainder(a[i] - b[i], 2 * M_PI)) > 1e-2) return false;
  return true;
}

bool same_tool(const std::optional<std::array<double, 3>>& a, const std::optional<std::array<double, 3>>& b) {
  if (!a || !b) return !a && !b;
  return std::abs((*a)[0] - (*b)[0]) < 1e-3 && std::abs((*a)[1] - (*b)[1]) < 1e-3 &&
         std::abs(std::remainder((*a)[2] - (*b)[2], 2 * M_PI)) < 1e-2;
}

// ---- SVG text -------------------------------------------------------------------------------------

std::string px(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", std::abs(v) < 0.05 ? 0.0 : v);
  return b;
}

std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

// The skills the domain's operators run, for their colours.
std::vector<std::string> domain_skills(const nlohmann::json& geometry) {
  std::vector<std::string> skills;
  if (geometry.is_object() && geometry.contains("operators") && geometry["operators"].is_object())
    for (const auto& [action, op] : geometry["operators"].items()) skills.push_back(skill_of(geometry, action));
  return skills;
}

constexpr const char* kStartColour = "#8c8c8c";

// World rectangle [u0, u1] x [v0, v1] drawn at (left, top) with `scale` px per m, v up.
struct Panel {
  double u0, u1, v0, v1, scale, left, top;
  double x(double u) const { return left + (u - u0) * scale; }
  double y(double v) const { return top + (v1 - v) * scale; }
  double width() const { return (u1 - u0) * scale; }
  double height() const { return (v1 - v0) * scale; }
  // Clamps a world point into the panel (for lines that would leave it).
  Vec2 clamp(const Vec2& p) const { return {std::clamp(p[0], u0, u1), std::clamp(p[1], v0, v1)}; }
};

std::string points(const Panel& p, const std::vector<Vec2>& pts) {
  std::string s;
  for (const auto& q : pts) {
    const Vec2 c = p.clamp(q);
    s += (s.empty() ? "" : " ") + px(p.x(c[0])) + "," + px(p.y(c[1]));
  }
  return s;
}

struct Bounds {
  double u0 = 1e9, u1 = -1e9, v0 = 1e9, v1 = -1e9;
  void add(double u, double v) { u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v); }
  void add(const std::vector<Vec2>& pts) {
    for (const auto& q : pts) add(q[0], q[1]);
  }
  void pad(double m) { u0 -= m, u1 += m, v0 -= m, v1 += m; }
};

class Svg {
 public:
  void raw(const std::string& s) { body_ << s << "\n"; }
  void text(double x, double y, const std::string& t, const std::string& attrs = "") {
    body_ << "<text x=\"" << px(x) << "\" y=\"" << px(y) << "\"" << (attrs.empty() ? "" : " " + attrs) << ">" << escape(t) << "</text>\n";
  }
  void line(double x1, double y1, double x2, double y2, const std::string& attrs) {
    body_ << "<line x1=\"" << px(x1) << "\" y1=\"" << px(y1) << "\" x2=\"" << px(x2) << "\" y2=\"" << px(y2) << "\" " << attrs << "/>\n";
  }
  void rect(double x, double y, double w, double h, const std::string& attrs) {
    body_ << "<rect x=\"" << px(x) << "\" y=\"" << px(y) << "\" width=\"" << px(w) << "\" height=\"" << px(h) << "\" " << attrs << "/>\n";
  }
  void circle(double cx, double cy, double r, const std::string& attrs) {
    body_ << "<circle cx=\"" << px(cx) << "\" cy=\"" << px(cy) << "\" r=\"" << px(r) << "\" " << attrs << "/>\n";
  }
  std::string document(double width, double height) const {
    std::ostringstream o;
    o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << px(width) << "\" height=\"" << px(height) << "\" viewBox=\"0 0 "
      << px(width) << " " << px(height) << "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\" font-size=\"12\">\n"
      << "<rect x=\"0\" y=\"0\" width=\"" << px(width) << "\" height=\"" << px(height) << "\" fill=\"#ffffff\"/>\n"
      << body_.str() << "</svg>\n";
    return o.str();
  }

 private:
  std::ostringstream body_;
};

std::string step_name(int k) { return std::to_string(k); }

// Labels of a sequence of drawn shapes: consecutive shapes that coincide share one label "2,3".
std::vector<std::string> merged_labels(const std::vector<bool>& same_as_previous, const std::vector<std::string>& names) {
  std::vector<std::string> labels(names.size());
  for (std::size_t i = 0; i < names.size();) {
    std::size_t j = i + 1;
    while (j < names.size() && same_as_previous[j]) ++j;
    std::string l;
    for (std::size_t k = i; k < j; ++k) l += (l.empty() ? "" : ",") + names[k];
    labels[i] = l;
    i = j;
  }
  return labels;
}

constexpr double kMargin = 20.0;
constexpr double kTopBox = 440.0;   // the top view fits in this many px
constexpr double kMaxScale = 700.0; // px per m
constexpr double kRowHeader = 44.0;
constexpr double kRowGap = 28.0;
constexpr double kPanelTitle = 18.0;

}  // namespace

std::string plan_svg(const nlohmann::json& geometry, const nlohmann::json& initial, const nlohmann::json& target,
                     const nlohmann::json& result, const std::string& title) {
  const Scene scene = read_scene(geometry);
  const SkillColours skill_colour(domain_skills(geometry));
  Config start;
  if (scene.has_tool) start.tool = std::array<double, 3>{0, 0, 0};
  start = overlay(start, initial, "initial");
  if (!result.is_object() || !result.contains("solutions") || !result["solutions"].is_array())
    throw std::invalid_argument("result: missing the 'solutions' array");
  const auto& sols = result["solutions"];

  // Every solution's steps (subgoal k reached by action k) and its target drawn in full.
  std::vector<std::vector<Step>> plans;
  std::vector<Config> targets;
  for (std::size_t k = 0; k < sols.size(); ++k) {
    const std::string where = "result.solutions[" + std::to_string(k) + "]";
    const auto& s = sols[k];
    if (!s.is_object() || !s.contains("subgoals") || !s["subgoals"].is_array())
      throw std::invalid_argument(where + ": missing the 'subgoals' array");
    const nlohmann::json actions = s.contains("actions") ? s["actions"] : s.value("skeleton", nlohmann::json::array());
    std::vector<Step> steps;
    Config c = start;
    for (std::size_t i = 0; i < s["subgoals"].size(); ++i) {
      c = overlay(c, s["subgoals"][i], where + ".subgoals[" + std::to_string(i) + "]");
      const std::string action = actions.is_array() && i < actions.size() && actions[i].is_string() ? actions[i].get<std::string>() : "?";
      steps.push_back({action, skill_of(geometry, action), c});
    }
    targets.push_back(overlay(c, target, "target"));
    plans.push_back(std::move(steps));
  }
  if (plans.empty()) targets.push_back(overlay(start, target, "target"));

  // One top-view frame for all rows: the table, the wall, the robot base and every shape drawn.
  Bounds top;
  top.add(scene.table_x[0], scene.table_y[0]);
  top.add(scene.table_x[1], scene.table_y[1]);
  if (scene.wall_y) top.add(scene.table_x[0], *scene.wall_y + 0.02);
  if (scene.reach) top.add(scene.base[0], scene.base[1]);
  const auto add_config = [&](const Config& c) {
    top.add(silhouette(c.object, scene.size, 0, 1));
    if (c.tool) top.add(hook_line(*c.tool, scene));
  };
  add_config(start);
  for (const auto& t : targets) add_config(t);
  for (const auto& p : plans)
    for (const auto& st : p) add_config(st.config);
  top.pad(0.04);
  const double scale = std::min({kMaxScale, kTopBox / (top.u1 - top.u0), kTopBox / (top.v1 - top.v0)});

  // Side view per solution: y-z (across the wall) when it flips the object (roll or pitch change),
  // x-z when it lifts it (its height changes).
  const auto side_axis = [&](const std::vector<Step>& p) -> int {
    bool flip = false, lift = false;
    const Config* before = &start;
    for (const auto& st : p) {
      flip |= st.config.object[3] != before->object[3] || st.config.object[4] != before->object[4];
      lift |= st.config.object[2] != start.object[2];
      before = &st.config;
    }
    return flip ? 1 : lift ? 0 : -1;
  };
  double side_width = 0.0;
  double z_top = 0.2;
  for (std::size_t k = 0; k < plans.size(); ++k) {
    const int a = side_axis(plans[k]);
    if (a < 0) continue;
    side_width = std::max(side_width, (a == 0 ? top.u1 - top.u0 : top.v1 - top.v0) * scale);
    for (const auto& st : plans[k]) z_top = std::max(z_top, st.config.object[2] + 0.5 * *std::max_element(scene.size.begin(), scene.size.end()));
    z_top = std::max(z_top, targets[k].object[2] + 0.5 * *std::max_element(scene.size.begin(), scene.size.end()));
  }
  z_top += 0.05;
  const double z_bottom = -0.05;
  const double side_height = (z_top - z_bottom) * scale;
  const double top_w = (top.u1 - top.u0) * scale, top_h = (top.v1 - top.v0) * scale;
  // Wide enough for the panels, and for the texts (estimated at the font's average advance: 9.5 px
  // per character at 16 px bold, 7.2 px at 12 px) so that nothing is cut off.
  double width = kMargin * 2 + top_w + (side_width > 0 ? 30.0 + side_width : 0.0);
  const auto fit_text = [&](double x, std::size_t chars, double advance) { width = std::max(width, x + chars * advance + kMargin); };
  const double row_h = kRowHeader + kPanelTitle + std::max(top_h, side_height);
  const double header_h = 64.0;
  const std::size_t rows = std::max<std::size_t>(plans.size(), 1);
  const double height = header_h + rows * row_h + (rows - 1) * kRowGap + kMargin + 24.0;

  Svg svg;
  svg.raw("<defs><pattern id=\"hatch\" width=\"6\" height=\"6\" patternUnits=\"userSpaceOnUse\" patternTransform=\"rotate(45)\">"
          "<line x1=\"0\" y1=\"0\" x2=\"0\" y2=\"6\" stroke=\"#9a8a70\" stroke-width=\"1.5\"/></pattern></defs>");
  svg.text(kMargin, 26, title, "font-size=\"16\" font-weight=\"bold\"");
  fit_text(kMargin, title.size(), 9.5);

  // Legend: the skills drawn, start, target, path.
  std::vector<std::string> skills_used;
  for (const auto& p : plans)
    for (const auto& st : p)
      if (std::find(skills_used.begin(), skills_used.end(), st.skill) == skills_used.end()) skills_used.push_back(st.skill);
  double lx = kMargin;
  const double ly = 48;
  const auto legend_box = [&](const std::string& label, const std::string& attrs) {
    svg.rect(lx, ly - 10, 16, 12, attrs);
    svg.text(lx + 21, ly, label);
    lx += 30 + 7.2 * label.size();
  };
  legend_box("start", std::string("fill=\"") + kStartColour + "\" fill-opacity=\"0.35\" stroke=\"" + kStartColour + "\"");
  for (const auto& s : skills_used)
    legend_box(s, "fill=\"" + skill_colour(s) + "\" fill-opacity=\"0.3\" stroke=\"" + skill_colour(s) + "\" stroke-width=\"1.5\"");
  legend_box("target", "fill=\"none\" stroke=\"#000000\" stroke-width=\"1.5\" stroke-dasharray=\"4,2\"");
  const std::string note = "numbers: step after which the object is there";
  svg.text(lx, ly, note);
  fit_text(lx, note.size(), 7.2);

  for (std::size_t row = 0; row < rows; ++row) {
    const double row_top = header_h + row * (row_h + kRowGap);
    const std::vector<Step> none;
    const std::vector<Step>& steps = plans.empty() ? none : plans[row];
    const Config& goal = targets[plans.empty() ? 0 : row];
    const std::string sol = std::to_string(row + 1);

    // Row header: the numbered skeleton in the skills' colours, then the numbers.
    if (plans.empty()) {
      svg.text(kMargin, row_top + 16, "no solution reached the target", "font-weight=\"bold\"");
    } else {
      const auto& s = sols[row];
      std::ostringstream head;
      head << "<text x=\"" << px(kMargin) << "\" y=\"" << px(row_top + 16) << "\" font-weight=\"bold\">solution " << sol << ":";
      for (std::size_t i = 0; i < steps.size(); ++i)
        head << (i ? " \xe2\x86\x92" : "") << " <tspan fill=\"" << skill_colour(steps[i].skill) << "\">" << (i + 1) << " "
             << escape(steps[i].action) << " (" << escape(steps[i].skill) << ")</tspan>";
      head << "</text>";
      svg.raw(head.str());
      std::size_t head_chars = 12;
      for (const auto& st : steps) head_chars += 8 + st.action.size() + st.skill.size();
      fit_text(kMargin, head_chars, 7.6);  // bold
      char stats[200];
      std::snprintf(stats, sizeof stats, "objective %.4f  \xc2\xb7  final error %.3g (m and rad)  \xc2\xb7  verified %s",
                    s.value("objective", std::nan("")), s.value("final_error", std::nan("")),
                    s.contains("verified") && s["verified"].is_boolean() ? (s["verified"].get<bool>() ? "yes" : "no") : "not checked");
      svg.text(kMargin, row_top + 34, stats, "fill=\"#444444\" xml:space=\"preserve\"");
    }

    // ---- top view
    const Panel tp{top.u0, top.u1, top.v0, top.v1, scale, kMargin, row_top + kRowHeader + kPanelTitle};
    svg.text(tp.left, tp.top - 5, "top view (x right, y up)", "fill=\"#444444\" font-size=\"11\"");
    const std::string clip = "clip-top-" + sol;
    svg.raw("<clipPath id=\"" + clip + "\"><rect x=\"" + px(tp.left) + "\" y=\"" + px(tp.top) + "\" width=\"" + px(tp.width()) +
            "\" height=\"" + px(tp.height()) + "\"/></clipPath>");
    svg.rect(tp.left, tp.top, tp.width(), tp.height(), "fill=\"#fbfbfb\" stroke=\"#cccccc\"");
    svg.rect(tp.x(scene.table_x[0]), tp.y(scene.table_y[1]), (scene.table_x[1] - scene.table_x[0]) * scale,
             (scene.table_y[1] - scene.table_y[0]) * scale, "class=\"table\" fill=\"#efe4d0\" stroke=\"#b8a27a\"");
    if (scene.reach) {
      // Over the table, translucent, so that the table shows through where the arm reaches.
      svg.raw("<g clip-path=\"url(#" + clip + ")\">");
      svg.circle(tp.x(scene.base[0]), tp.y(scene.base[1]), *scene.reach * scale,
                 "class=\"reach\" fill=\"#ffd84a\" fill-opacity=\"0.25\" stroke=\"#c9a100\" stroke-width=\"1.5\" stroke-dasharray=\"6,3\"");
      svg.raw("</g>");
      svg.circle(tp.x(scene.base[0]), tp.y(scene.base[1]), 5, "class=\"robot\" fill=\"#333333\"");
      svg.text(tp.x(scene.base[0]) + 8, tp.y(scene.base[1]) + 4, "robot base", "font-size=\"11\"");
      svg.text(tp.x(scene.base[0]) + 8, tp.y(scene.base[1]) - 10, "reach " + px(*scene.reach * 100.0) + " cm (dashed arc)",
               "fill=\"#8a7000\" font-size=\"11\"");
    }
    if (scene.wall_y) {
      svg.rect(tp.x(scene.table_x[0]), tp.y(*scene.wall_y + 0.015), (scene.table_x[1] - scene.table_x[0]) * scale, 0.015 * scale,
               "class=\"wall\" fill=\"url(#hatch)\" stroke=\"#555555\"");
      svg.text(tp.x(scene.table_x[1]) - 4, tp.y(*scene.wall_y) + 14, "wall", "fill=\"#555555\" text-anchor=\"end\" font-size=\"11\"");
    }
    if (scene.edge_x) {
      svg.line(tp.x(*scene.edge_x), tp.y(scene.table_y[0]), tp.x(*scene.edge_x), tp.y(scene.table_y[1]),
               "class=\"edge\" stroke=\"#2a9d3a\" stroke-width=\"3\"");
      svg.text(tp.x(*scene.edge_x) - 5, tp.y(scene.table_y[0]) - 6, "table edge", "fill=\"#2a9d3a\" text-anchor=\"end\" font-size=\"11\"");
    }

    // The tool (PM): at the start and wherever a step moved it.
    if (start.tool) {
      std::vector<std::optional<std::array<double, 3>>> tools{start.tool};
      std::vector<std::string> names{"start"}, colours{kStartColour};
      for (std::size_t i = 0; i < steps.size(); ++i) {
        tools.push_back(steps[i].config.tool);
        names.push_back(step_name(static_cast<int>(i + 1)));
        colours.push_back(skill_colour(steps[i].skill));
      }
      for (std::size_t i = 0; i < tools.size(); ++i) {
        if (!tools[i] || (i > 0 && same_tool(tools[i], tools[i - 1]))) continue;
        const auto l = hook_line(*tools[i], scene);
        svg.raw("<polyline class=\"tool\" data-solution=\"" + sol + "\" data-step=\"" + names[i] + "\" points=\"" + points(tp, l) +
                "\" fill=\"none\" stroke=\"" + colours[i] + "\" stroke-opacity=\"0.55\" stroke-width=\"" +
                px(std::max(2.0, scene.hook_thickness * scale)) + "\" stroke-linejoin=\"miter\"/>");
        const Vec2 lab = tp.clamp(l[0]);
        svg.text(tp.x(lab[0]) + 4, tp.y(lab[1]) + 4, "hook " + names[i], "fill=\"" + colours[i] + "\" font-size=\"10\"");
      }
    }

    // Object footprints and the path of the object's centre.
    std::vector<Config> seq{start};
    std::vector<std::string> names{"start"}, colours{kStartColour};
    for (std::size_t i = 0; i < steps.size(); ++i) {
      seq.push_back(steps[i].config);
      names.push_back(step_name(static_cast<int>(i + 1)));
      colours.push_back(skill_colour(steps[i].skill));
    }
    std::vector<bool> same(seq.size(), false);
    for (std::size_t i = 1; i < seq.size(); ++i) same[i] = same_pose(seq[i].object, seq[i - 1].object);
    const std::vector<std::string> labels = merged_labels(same, names);

    const auto draw_view = [&](const Panel& p, int a, int b, const char* cls) {
      const auto centre = [&](const Config& c) { return Vec2{c.object[a], c.object[b]}; };
      for (std::size_t i = 1; i < seq.size(); ++i) {
        if (same[i]) continue;
        const Vec2 p0 = p.clamp(centre(seq[i - 1])), p1 = p.clamp(centre(seq[i]));
        svg.line(p.x(p0[0]), p.y(p0[1]), p.x(p1[0]), p.y(p1[1]),
                 "class=\"path\" stroke=\"" + colours[i] + "\" stroke-width=\"2.5\" stroke-linecap=\"round\"");
      }
      for (std::size_t i = 0; i < seq.size(); ++i) {
        const auto hull = silhouette(seq[i].object, scene.size, a, b);
        // A step that left the object where it was (it moved the tool or the gripper) is only outlined,
        // dotted, so that the shape keeps the colour of the step that put the object there.
        const std::string style = i == 0     ? "fill=\"" + colours[i] + "\" fill-opacity=\"0.35\""
                                  : same[i] ? "fill=\"none\" stroke-dasharray=\"2,3\""
                                            : "fill=\"" + colours[i] + "\" fill-opacity=\"0.22\"";
        svg.raw(std::string("<polygon class=\"") + cls + "\" data-solution=\"" + sol + "\" data-step=\"" + names[i] + "\" points=\"" +
                points(p, hull) + "\" " + style + " stroke=\"" + colours[i] + "\" stroke-width=\"1.5\"/>");
      }
      const auto goal_hull = silhouette(goal.object, scene.size, a, b);
      svg.raw(std::string("<polygon class=\"") + cls + "\" data-solution=\"" + sol + "\" data-step=\"target\" points=\"" +
              points(p, goal_hull) + "\" fill=\"none\" stroke=\"#000000\" stroke-width=\"1.5\" stroke-dasharray=\"5,3\"/>");
      // Labels last so that no shape hides them; coinciding shapes share one label ("2,3"). A label
      // goes above-right of its shape's centre, or to the first other corner where it overlaps no
      // label placed before (shapes a few mm apart, like a box before and after a pivot).
      std::vector<std::array<double, 4>> placed;  // x0, y0, x1, y1 in px; the centre dots first
      for (std::size_t i = 0; i < seq.size(); ++i) {
        if (labels[i].empty()) continue;
        const Vec2 c = p.clamp(centre(seq[i]));
        placed.push_back({p.x(c[0]) - 3, p.y(c[1]) - 3, p.x(c[0]) + 3, p.y(c[1]) + 3});
      }
      for (std::size_t i = 0; i < seq.size(); ++i) {
        if (labels[i].empty()) continue;
        const Vec2 c = p.clamp(centre(seq[i]));
        const double cx = p.x(c[0]), cy = p.y(c[1]);
        const double w = 7.5 * labels[i].size(), h = 12.0;
        const std::array<Vec2, 4> offsets{Vec2{5, -5}, Vec2{5, 15}, Vec2{-5 - w, -5}, Vec2{-5 - w, 15}};
        Vec2 at = offsets[0];
        for (const auto& o : offsets) {
          const std::array<double, 4> box{cx + o[0], cy + o[1] - h, cx + o[0] + w, cy + o[1]};
          const bool free = std::none_of(placed.begin(), placed.end(), [&](const std::array<double, 4>& b) {
            return box[0] < b[2] && b[0] < box[2] && box[1] < b[3] && b[1] < box[3];
          });
          if (free) {
            at = o;
            break;
          }
        }
        placed.push_back({cx + at[0], cy + at[1] - h, cx + at[0] + w, cy + at[1]});
        svg.circle(cx, cy, 3, "fill=\"" + colours[i] + "\"");
        svg.text(cx + at[0], cy + at[1], labels[i],
                 "fill=\"" + colours[i] + "\" font-weight=\"bold\" stroke=\"#ffffff\" stroke-width=\"3\" paint-order=\"stroke\"");
      }
      const Vec2 g = p.clamp(centre(goal));
      Bounds gb;
      gb.add(goal_hull);
      svg.text(p.x(g[0]), p.y(std::min(gb.v0, p.v1)) + 13, "target",
               "text-anchor=\"middle\" font-size=\"11\" stroke=\"#ffffff\" stroke-width=\"3\" paint-order=\"stroke\"");
    };
    draw_view(tp, 0, 1, "footprint");

    // Scale bar: 10 cm.
    const double sb_x = tp.left + 10, sb_y = tp.top + tp.height() - 12;
    svg.line(sb_x, sb_y, sb_x + 0.1 * scale, sb_y, "stroke=\"#000000\" stroke-width=\"2\"");
    svg.text(sb_x + 0.05 * scale, sb_y - 5, "10 cm", "text-anchor=\"middle\" font-size=\"10\"");

    // ---- side view
    const int axis = side_axis(steps);
    if (axis >= 0) {
      const double u0 = axis == 0 ? top.u0 : top.v0, u1 = axis == 0 ? top.u1 : top.v1;
      const Panel sp{u0, u1, z_bottom, z_top, scale, kMargin + top_w + 30.0, row_top + kRowHeader + kPanelTitle};
      svg.text(sp.left, sp.top - 5, axis == 0 ? "side view (x right, z up)" : "side view (y right, z up: looking along the wall)",
               "fill=\"#444444\" font-size=\"11\"");
      svg.rect(sp.left, sp.top, sp.width(), sp.height(), "fill=\"#fbfbfb\" stroke=\"#cccccc\"");
      const Vec2 tr = axis == 0 ? scene.table_x : scene.table_y;
      const double t0 = std::max(tr[0], u0), t1 = std::min(tr[1], u1);
      svg.rect(sp.x(t0), sp.y(scene.table_z), (t1 - t0) * scale, std::min(0.03, scene.table_z - z_bottom) * scale,
               "class=\"table\" fill=\"url(#hatch)\" stroke=\"#b8a27a\"");
      if (axis == 1 && scene.wall_y) {
        const double w0 = *scene.wall_y, w1 = std::min(*scene.wall_y + 0.015, u1);
        svg.rect(sp.x(w0), sp.y(z_top), (w1 - w0) * scale, (z_top - scene.table_z) * scale, "class=\"wall\" fill=\"url(#hatch)\" stroke=\"#555555\"");
        svg.text(sp.x(w0) - 4, sp.y(z_top) + 14, "wall", "fill=\"#555555\" text-anchor=\"end\" font-size=\"11\"");
      }
      if (axis == 0 && scene.edge_x && *scene.edge_x < u1) {
        svg.line(sp.x(*scene.edge_x), sp.y(scene.table_z), sp.x(*scene.edge_x), sp.y(z_bottom), "class=\"edge\" stroke=\"#2a9d3a\" stroke-width=\"3\"");
        svg.text(sp.x(*scene.edge_x) - 4, sp.y(z_bottom) - 2, "table edge", "fill=\"#2a9d3a\" text-anchor=\"end\" font-size=\"10\"");
      }
      draw_view(sp, axis, 2, "side-footprint");
    }
  }
  return svg.document(width, height);
}

}  // namespace lsp::planner
