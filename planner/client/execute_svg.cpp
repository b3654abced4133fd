#include "planner/client/execute_svg.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>
#include <vector>

#include "planner/client/skill_colours.hpp"

namespace lsp::planner {
namespace {

using P2 = std::array<double, 2>;

// R = Rz(yaw) Ry(pitch) Rx(roll) applied to v.
std::array<double, 3> rotate(const nlohmann::json& pose, const std::array<double, 3>& v) {
  const double r = pose[3], p = pose[4], y = pose[5];
  const double cr = std::cos(r), sr = std::sin(r), cp = std::cos(p), sp = std::sin(p), cy = std::cos(y), sy = std::sin(y);
  const double R[3][3] = {{cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr},
                          {sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr},
                          {-sp, cp * sr, cp * cr}};
  return {R[0][0] * v[0] + R[0][1] * v[1] + R[0][2] * v[2], R[1][0] * v[0] + R[1][1] * v[1] + R[1][2] * v[2],
          R[2][0] * v[0] + R[2][1] * v[1] + R[2][2] * v[2]};
}

// Convex hull (monotone chain) of points.
std::vector<P2> hull(std::vector<P2> p) {
  std::sort(p.begin(), p.end());
  if (p.size() < 3) return p;
  std::vector<P2> h(2 * p.size());
  std::size_t k = 0;
  auto cross = [](const P2& o, const P2& a, const P2& b) { return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]); };
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

// The box's silhouette projected on world axes (a, b): 0 = x, 1 = y, 2 = z.
std::vector<P2> silhouette(const nlohmann::json& pose, const nlohmann::json& size, int a, int b) {
  std::vector<P2> pts;
  for (int i = 0; i < 8; ++i) {
    const std::array<double, 3> c{(i & 1 ? 0.5 : -0.5) * size[0].get<double>(), (i & 2 ? 0.5 : -0.5) * size[1].get<double>(),
                                  (i & 4 ? 0.5 : -0.5) * size[2].get<double>()};
    const auto w = rotate(pose, c);
    pts.push_back({pose[a].get<double>() + w[a], pose[b].get<double>() + w[b]});
  }
  return hull(pts);
}

struct View {
  double x0, y0, w, h;  // pixel box
  double u_lo, u_hi, v_lo, v_hi;  // world box
  double px(double u) const { return x0 + (u - u_lo) / (u_hi - u_lo) * w; }
  double py(double v) const { return y0 + h - (v - v_lo) / (v_hi - v_lo) * h; }
};

std::string escaped(const std::string& t) {
  std::string s;
  for (char c : t) s += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : std::string(1, c);
  return s;
}

std::string num(double v) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1) << v;
  return s.str();
}

std::string points(const View& v, const std::vector<P2>& p) {
  std::string s;
  for (const auto& q : p) s += num(v.px(q[0])) + "," + num(v.py(q[1])) + " ";
  return s;
}

}  // namespace

std::string execute_svg(const nlohmann::json& r, const std::string& title) {
  const auto& sc = r.at("scene");
  const auto& samples = r.at("samples");
  std::vector<std::string> shown;
  for (const auto& s : samples) shown.push_back(s.at("skill").get<std::string>());
  const SkillColours colour_of(shown);
  const auto& size = sc.at("object_size");
  const double tz = sc.at("table_z").get<double>();
  const bool wall = !sc.at("wall_y").is_null();
  // Side view: along the wall's normal when there is a wall (pivots show), else along x.
  const int side_u = wall ? 1 : 0;
  // World boxes: the table with a margin, grown to every sampled object and hand position.
  const double reach = 0.1 + 0.5 * std::max({size[0].get<double>(), size[1].get<double>(), size[2].get<double>()}) * std::sqrt(3.0);
  double zmin = tz - 0.05, zmax = tz + 0.2;
  double ux_lo = sc.at("table_x")[0].get<double>() - 0.15, ux_hi = sc.at("table_x")[1].get<double>() + 0.15;
  double uy_lo = sc.at("table_y")[0].get<double>() - 0.1, uy_hi = sc.at("table_y")[1].get<double>() + 0.1;
  for (const auto& s : samples)
    for (const char* part : {"object", "hand"}) {
      const auto& p = s.at(part);
      ux_lo = std::min(ux_lo, p[0].get<double>() - reach), ux_hi = std::max(ux_hi, p[0].get<double>() + reach);
      uy_lo = std::min(uy_lo, p[1].get<double>() - reach), uy_hi = std::max(uy_hi, p[1].get<double>() + reach);
      zmin = std::min(zmin, p[2].get<double>() - reach), zmax = std::max(zmax, p[2].get<double>() + reach);
    }
  const double scale = 520.0 / std::max(ux_hi - ux_lo, uy_hi - uy_lo);
  View top{20, 50, (ux_hi - ux_lo) * scale, (uy_hi - uy_lo) * scale, ux_lo, ux_hi, uy_lo, uy_hi};
  const double s_lo = side_u == 0 ? ux_lo : uy_lo, s_hi = side_u == 0 ? ux_hi : uy_hi;
  View side{top.x0 + top.w + 40, 50, (s_hi - s_lo) * scale, (zmax - zmin) * scale, s_lo, s_hi, zmin, zmax};
  const double W = side.x0 + side.w + 20, H = std::max(top.h, side.h) + 110;
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(W) << "\" height=\"" << num(H) << "\" viewBox=\"0 0 " << num(W) << " "
    << num(H) << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  o << "<text x=\"20\" y=\"20\" font-size=\"14\">" << escaped(title) << "</text>\n";
  o << "<text x=\"" << num(top.x0) << "\" y=\"42\">top view (x right, y up)</text>\n";
  o << "<text x=\"" << num(side.x0) << "\" y=\"42\">side view (" << (side_u == 0 ? "x" : "y") << " right, z up)</text>\n";
  // Scene.
  o << "<rect x=\"" << num(top.px(sc["table_x"][0])) << "\" y=\"" << num(top.py(sc["table_y"][1])) << "\" width=\""
    << num((sc["table_x"][1].get<double>() - sc["table_x"][0].get<double>()) * scale) << "\" height=\""
    << num((sc["table_y"][1].get<double>() - sc["table_y"][0].get<double>()) * scale) << "\" fill=\"#f3ead9\" stroke=\"#a08060\"/>\n";
  const auto& tu = side_u == 0 ? sc["table_x"] : sc["table_y"];
  o << "<line x1=\"" << num(side.px(tu[0])) << "\" y1=\"" << num(side.py(tz)) << "\" x2=\"" << num(side.px(tu[1])) << "\" y2=\"" << num(side.py(tz))
    << "\" stroke=\"#a08060\" stroke-width=\"3\"/>\n";
  if (wall) {
    const double wy = sc["wall_y"].get<double>();
    o << "<line x1=\"" << num(top.px(ux_lo)) << "\" y1=\"" << num(top.py(wy)) << "\" x2=\"" << num(top.px(ux_hi)) << "\" y2=\"" << num(top.py(wy))
      << "\" stroke=\"#555\" stroke-width=\"4\"/>\n";
    o << "<line x1=\"" << num(side.px(wy)) << "\" y1=\"" << num(side.py(tz)) << "\" x2=\"" << num(side.px(wy)) << "\" y2=\"" << num(side.py(tz + 0.3))
      << "\" stroke=\"#555\" stroke-width=\"4\"/>\n";
  }
  // Footprints every 0.5 s, the first solid.
  std::map<std::string, bool> skills;
  double next = -1.0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto& s = samples[i];
    const double t = s.at("t").get<double>();
    const std::string skill = s.at("skill").get<std::string>();
    skills[skill] = true;
    if (t < next && i + 1 != samples.size()) continue;
    next = t + 0.5;
    const std::string c = colour_of(skill);
    const double op = i == 0 ? 0.6 : 0.08;
    o << "<polygon class=\"footprint\" data-skill=\"" << skill << "\" points=\"" << points(top, silhouette(s["object"], size, 0, 1)) << "\" fill=\"" << c
      << "\" fill-opacity=\"" << op << "\" stroke=\"" << c << "\" stroke-width=\"0.8\"/>\n";
    o << "<polygon class=\"side-footprint\" data-skill=\"" << skill << "\" points=\"" << points(side, silhouette(s["object"], size, side_u, 2))
      << "\" fill=\"" << c << "\" fill-opacity=\"" << op << "\" stroke=\"" << c << "\" stroke-width=\"0.8\"/>\n";
    if (!sc.at("hook").is_null()) {
      const auto& tl = s.at("tool");
      const double L = sc["hook"]["handle"], B = sc["hook"]["bar"], yaw = tl[2];
      const double x = tl[0], y = tl[1], cy = std::cos(yaw), sy = std::sin(yaw);
      o << "<polyline class=\"tool\" points=\"" << num(top.px(x + L * cy)) << "," << num(top.py(y + L * sy)) << " " << num(top.px(x)) << ","
        << num(top.py(y)) << " " << num(top.px(x - B * sy)) << "," << num(top.py(y + B * cy)) << "\" fill=\"none\" stroke=\"#c89000\" stroke-opacity=\"0.4\"/>\n";
    }
  }
  // Hand paths, one polyline per run of samples of the same step.
  for (std::size_t i = 0; i < samples.size();) {
    std::size_t j = i;
    const int step = samples[i].at("step").get<int>();
    std::vector<P2> tp, sp;
    while (j < samples.size() && samples[j].at("step").get<int>() == step) {
      const auto& h = samples[j]["hand"];
      tp.push_back({h[0].get<double>(), h[1].get<double>()});
      sp.push_back({h[side_u].get<double>(), h[2].get<double>()});
      ++j;
    }
    const std::string c = colour_of(samples[i].at("skill").get<std::string>());
    o << "<polyline class=\"hand-path\" data-step=\"" << step << "\" points=\"" << points(top, tp) << "\" fill=\"none\" stroke=\"" << c
      << "\" stroke-dasharray=\"3,2\"/>\n";
    o << "<polyline class=\"hand-path\" data-step=\"" << step << "\" points=\"" << points(side, sp) << "\" fill=\"none\" stroke=\"" << c
      << "\" stroke-dasharray=\"3,2\"/>\n";
    i = j;
  }
  // Disturbance.
  bool marked = false;
  for (const auto& s : samples) {
    if (!s.at("disturbed").get<bool>()) continue;
    const auto& ob = s["object"];
    o << "<circle class=\"disturbance\" cx=\"" << num(top.px(ob[0])) << "\" cy=\"" << num(top.py(ob[1])) << "\" r=\"4\" fill=\"red\"/>\n";
    o << "<circle class=\"disturbance\" cx=\"" << num(side.px(ob[side_u])) << "\" cy=\"" << num(side.py(ob[2])) << "\" r=\"4\" fill=\"red\"/>\n";
    if (!marked && r.contains("disturbance")) {
      const auto& f = r["disturbance"]["force"];
      o << "<text x=\"" << num(top.px(ob[0]) + 6) << "\" y=\"" << num(top.py(ob[1]) - 6) << "\" fill=\"red\">push (" << num(f[0]) << ", " << num(f[1])
        << ", " << num(f[2]) << ") N</text>\n";
    }
    marked = true;
  }
  // Target: the scored object entries, the rest from the executed final pose.
  if (r.contains("target") && r["target"].contains("object")) {
    nlohmann::json tgt = r.at("final").at("object");
    const auto& scored = r.value("target_scored", nlohmann::json::array());
    for (const auto& c : scored)
      if (c.get<int>() < 6) tgt[c.get<int>()] = r["target"]["object"][c.get<int>()];
    o << "<polygon class=\"target\" points=\"" << points(top, silhouette(tgt, size, 0, 1)) << "\" fill=\"none\" stroke=\"black\" stroke-dasharray=\"5,3\"/>\n";
    o << "<polygon class=\"target\" points=\"" << points(side, silhouette(tgt, size, side_u, 2))
      << "\" fill=\"none\" stroke=\"black\" stroke-dasharray=\"5,3\"/>\n";
  }
  // Legend.
  double lx = 20;
  const double ly = std::max(top.y0 + top.h, side.y0 + side.h) + 30;
  for (const auto& [k, v] : skills) {
    o << "<rect x=\"" << num(lx) << "\" y=\"" << num(ly - 10) << "\" width=\"12\" height=\"12\" fill=\"" << colour_of(k) << "\"/><text x=\"" << num(lx + 16)
      << "\" y=\"" << num(ly) << "\">" << k << "</text>\n";
    lx += 80;
  }
  o << "<text x=\"" << num(lx) << "\" y=\"" << num(ly) << "\">footprint every 0.5 s, dashed: hand path; black dashed: target; red: push acting; final error "
    << std::setprecision(3) << r.value("final_error", 0.0) << "</text>\n";
  o << "</svg>\n";
  return o.str();
}

}  // namespace lsp::planner
