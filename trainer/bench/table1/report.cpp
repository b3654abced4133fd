#include "trainer/bench/table1/report.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "common/report/bench_report.hpp"
#include "common/report/line_chart.hpp"
#include "trainer/bench/table1/budgets.hpp"
#include "trainer/bench/table1/job_common.hpp"
#include "trainer/ttpi/metrics.hpp"

namespace lsp::trainer::table1 {
namespace {

using report::fixed;

std::string method_label(const std::string& m) { return m == "ttpi" ? "TTPI" : m == "sac" ? "SAC" : m == "ppo" ? "PPO" : m; }

struct Stats {
  report::MeanStd ms;
  double min = NAN;
};
Stats stats(const std::vector<double>& v) {
  Stats s{report::mean_std(v), NAN};
  for (double x : v)
    if (std::isfinite(x)) s.min = std::isfinite(s.min) ? std::min(s.min, x) : x;
  return s;
}
std::string show(const Stats& s, int d) {
  if (s.ms.n == 0) return "NA";
  return fixed(s.ms, d) + " (" + fixed(s.min, d) + ")";
}

}  // namespace

void report(const BatchRequest& req, const std::filesystem::path& dir, const ReportFiles& files, std::ostream& out) {
  const report::Table raw = report::read_csv(dir / "results.csv");
  std::vector<batch::Row> rows;
  for (const auto& cells : raw.rows) {
    batch::Row r;
    for (std::size_t c = 0; c < raw.columns.size(); ++c) r[raw.columns[c]] = cells[c];
    rows.push_back(std::move(r));
  }
  // Value prediction against the reference returns of the row's skill and TTPI profile.
  std::map<std::string, double> vp_ref;
  std::map<std::string, std::string> ref_source;
  for (const auto& r : rows) {
    if (r.at("method") != "reference") continue;
    ref_source[r.at("profile") + "/" + r.at("skill")] = r.at("source") + ", success " + r.at("success_rate");
  }
  report::Table with_ref;
  with_ref.columns = raw.columns;
  with_ref.columns.push_back("value_prediction_reference");
  for (const auto& r : rows) {
    double v = NAN;
    if (r.at("method") != "reference") {
      const Eigen::VectorXd values = read_pair_values(dir / "jobs" / r.at("id"));
      // TTPI rows are filed under their profile, SAC / PPO rows under their budget.
      const std::string prof = r.at("method") == "ttpi" ? r.at("budget") : budget(r.at("budget")).ttpi_profile;
      const Eigen::VectorXd ref = read_pair_values(dir / "jobs" / reference_id(prof, r.at("skill")));
      if (values.size() > 0 && values.size() == ref.size()) v = value_prediction(values, ref);
    }
    vp_ref[r.at("id")] = v;
    std::vector<std::string> cells;
    for (const auto& c : raw.columns) cells.push_back(r.at(c));
    cells.push_back(cell(v));
    with_ref.add_row(cells);
  }
  report::write_csv(with_ref, dir / "rows_with_reference.csv");

  report::Table summary;
  summary.columns = {"budget", "skill", "method", "seeds", "success_mean", "success_std", "success_min", "value_prediction_mean",
                     "value_prediction_std", "value_prediction_min", "vp_reference_mean", "vp_reference_std", "vp_reference_min",
                     "train_seconds_mean", "budget_seconds_mean", "transitions_mean", "paper_success", "paper_value_prediction", "paper_minutes"};
  report::Table curves;
  curves.columns = {"budget", "skill", "method", "seed", "clock_seconds", "transitions", "success", "value_prediction", "validation_success"};
  for (const std::string& bn : req.budgets) {
    const Budget& b = budget(bn);
    report::Table t;
    t.columns = {"skill", "method", "seeds", "success mean ± std (min)", "success (paper)", "value pred. own returns", "value pred. (paper)",
                 "value pred. reference", "train s (mean)", "transitions (mean)", "time min (paper)"};
    for (const std::string& skill : req.skills) {
      for (const std::string& m : req.methods) {
        std::vector<double> succ, vp, vr, secs, budget_s, trans;
        std::vector<std::pair<int, std::string>> jobs;
        for (const auto& r : rows) {
          if (r.at("skill") != skill || r.at("method") != m) continue;
          const bool mine = m == "ttpi" ? r.at("budget") == b.ttpi_profile : r.at("budget") == bn;
          if (!mine) continue;
          succ.push_back(number(r.at("success_rate")));
          vp.push_back(number(r.at("value_prediction")));
          vr.push_back(vp_ref[r.at("id")]);
          secs.push_back(number(r.at("train_seconds")));
          budget_s.push_back(number(r.at("budget_seconds")));
          trans.push_back(number(r.at("transitions")));
          jobs.emplace_back(std::stoi(r.at("seed")), r.at("id"));
        }
        const auto paper = paper_cell(skill, m);
        const Stats s = stats(succ), v = stats(vp), w = stats(vr), ts = stats(secs), bs = stats(budget_s), tr = stats(trans);
        t.add_row({skill, method_label(m), std::to_string(s.ms.n), show(s, 3), paper ? fixed(paper->success, 2) : "NA", show(v, 3),
                   paper ? fixed(paper->prediction, 2) : "NA", show(w, 3), fixed(ts.ms.mean, 1), tr.ms.n ? fixed(tr.ms.mean, 0) : "NA",
                   paper ? fixed(paper->minutes, 1) : "NA"});
        summary.add_row({bn, skill, m, std::to_string(s.ms.n), cell(s.ms.mean), cell(s.ms.std), cell(s.min), cell(v.ms.mean), cell(v.ms.std),
                         cell(v.min), cell(w.ms.mean), cell(w.ms.std), cell(w.min), cell(ts.ms.mean), cell(bs.ms.mean), cell(tr.ms.mean),
                         paper ? cell(paper->success) : "NA", paper ? cell(paper->prediction) : "NA", paper ? cell(paper->minutes) : "NA"});
        for (const auto& [seed, id] : jobs)
          for (const CurvePoint& p : read_curve(dir / "jobs" / id))
            curves.add_row({bn, skill, m, std::to_string(seed), cell(p.clock_seconds), cell(p.transitions), cell(p.success), cell(p.value_prediction),
                            cell(p.validation_success)});
      }
    }
    out << "\nTable I — budget " << bn << " (" << b.help << "; " << req.starts << " starts, " << req.pairs
        << " state pairs of the whole box, the same for every method; seeds 1.." << req.seeds << "; mean ± std (min) over seeds; "
        << "training time on the " << req.clock << " clock)\n\n";
    report::print_markdown(t, out);
    out << "\nReference returns (value pred. reference):";
    for (const std::string& skill : req.skills) {
      const auto it = ref_source.find(b.ttpi_profile + "/" + skill);
      out << "\n- " << skill << ": " << (it == ref_source.end() ? "not computed yet" : it->second);
    }
    out << "\n";
  }
  report::write_csv(curves, dir / "curves.csv");
  if (!files.csv.empty()) report::write_csv(summary, files.csv);

  if (!files.svg_dir.empty()) {
    std::filesystem::create_directories(files.svg_dir);
    for (const std::string& bn : req.budgets)
      for (const std::string& skill : req.skills) {
        report::LineChart succ{"Table I " + bn + ", " + skill + ": success on the curve starts", "training time, s (" + req.clock + " clock)",
                              "success rate", {}, true, 0.0, 1.0};
        report::LineChart pred{"Table I " + bn + ", " + skill + ": value prediction on the curve pairs", succ.x_label, "value prediction", {},
                              true, 0.0, 1.0};
        std::map<std::string, std::pair<report::LineSeries, report::LineSeries>> lines;
        for (const auto& r : curves.rows) {
          if (r[0] != bn || r[1] != skill) continue;
          const std::string key = r[2] + "/" + r[3];
          auto& [s, p] = lines[key];
          s.name = p.name = method_label(r[2]);
          s.x.push_back(number(r[4]));
          s.y.push_back(number(r[6]));
          p.x.push_back(number(r[4]));
          p.y.push_back(number(r[7]));
        }
        for (auto& [k, sp] : lines) succ.series.push_back(sp.first), pred.series.push_back(sp.second);
        report::write_svg(std::vector<report::LineChart>{succ, pred}, files.svg_dir / ("table1_" + bn + "_" + skill + ".svg"));
      }
  }
  if (!files.svg.empty() && !req.budgets.empty()) {
    const std::string bn = req.budgets.front();
    report::BarChart sc{"Table I (" + bn + "): success rate, mean over seeds", "success rate", req.skills, {}, false};
    report::BarChart vc{"Table I (" + bn + "): value prediction (own returns), mean over seeds", "fraction of pairs ordered right", req.skills, {}, false};
    for (const std::string& m : req.methods) {
      report::BarSeries s{method_label(m), {}, {}}, ps{method_label(m) + " (paper)", {}, {}}, v{method_label(m), {}, {}},
          pv{method_label(m) + " (paper)", {}, {}};
      for (const std::string& skill : req.skills) {
        double sm = NAN, vm = NAN, se = NAN, ve = NAN;
        for (const auto& r : summary.rows)
          if (r[0] == bn && r[1] == skill && r[2] == m) sm = number(r[4]), se = number(r[5]), vm = number(r[7]), ve = number(r[8]);
        const auto paper = paper_cell(skill, m);
        s.values.push_back(sm), s.errors.push_back(se), v.values.push_back(vm), v.errors.push_back(ve);
        ps.values.push_back(paper ? paper->success : NAN), pv.values.push_back(paper ? paper->prediction : NAN);
      }
      sc.series.push_back(s), sc.series.push_back(ps), vc.series.push_back(v), vc.series.push_back(pv);
    }
    report::write_svg(std::vector<report::BarChart>{sc, vc}, files.svg);
  }
}

}  // namespace lsp::trainer::table1
