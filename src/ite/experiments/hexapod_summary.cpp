#include "ite/experiments/hexapod_summary.hpp"

#include <algorithm>
#include <map>

#include <fmt/format.h>

#include "ite/core/statistics.hpp"
#include "ite/io/csv.hpp"

namespace ite::experiments {

using Json = nlohmann::ordered_json;

namespace {

struct Quartiles {
  double q25{0.0};
  double median{0.0};
  double q75{0.0};
};

Quartiles quartiles(const std::vector<double>& v) {
  return {quantile(v, 0.25), quantile(v, 0.5), quantile(v, 0.75)};
}

Json quartiles_json(const Quartiles& q) {
  Json j;
  j["median"] = q.median;
  j["q25"] = q.q25;
  j["q75"] = q.q75;
  return j;
}

}  // namespace

double performance_after(const CellResult& r, int trials) {
  if (r.curve.empty()) {
    return 0.0;
  }
  return r.curve[static_cast<std::size_t>(std::min<int>(trials, static_cast<int>(r.curve.size())) - 1)];
}

namespace {

Json summary_json(const Plan& plan, const std::vector<CellResult>& rows,
                  const std::vector<std::string>& map_paths, std::string& summary_csv) {
  Json s;
  s["experiment"] = plan.name;
  s["scale"] = plan.scale;
  s["maps"] = map_paths;
  s["replicates"] = plan.replicates;
  s["budget"] = plan.budget;
  s["stop_criterion"] = plan.use_stop;
  s["adaptations"] = rows.size();
  Json conditions = Json::array();
  io::CsvWriter table({"condition", "label", "slope_deg", "method", "n", "median_trials",
                       "q25_trials", "q75_trials", "median_performance", "q25_performance",
                       "q75_performance", "reference", "beats_reference",
                       "median_adaptation_time_s"},
                      "the summary.csv of ite experiment");
  for (const Condition& c : plan.conditions) {
    Json jc;
    jc["condition"] = c.name;
    jc["label"] = c.label;
    jc["slope_deg"] = c.slope_deg;
    Json methods;
    for (const std::string& m : plan.methods) {
      std::vector<double> trials;
      std::vector<double> perf;
      std::vector<double> time_s;
      double reference = 0.0;
      int beats = 0;
      std::map<int, std::vector<double>> at;
      for (const CellResult& r : rows) {
        if (r.condition != c.name || r.method != m) {
          continue;
        }
        trials.push_back(r.trials);
        perf.push_back(r.best_measured);
        time_s.push_back(r.trials * 5.0 + r.compute_s);
        reference = r.reference;
        beats += r.best_measured > r.reference ? 1 : 0;
        for (int k : plan.checkpoints) {
          at[k].push_back(performance_after(r, k));
        }
      }
      if (trials.empty()) {
        continue;
      }
      Json jm;
      jm["n"] = trials.size();
      jm["trials"] = quartiles_json(quartiles(trials));
      jm["performance"] = quartiles_json(quartiles(perf));
      jm["speed_m_s"] = median(perf) / 5.0;
      jm["adaptation_time_s"] = median(time_s);
      jm["reference"] = reference;
      jm["beats_reference"] = beats;
      for (int k : plan.checkpoints) {
        jm[fmt::format("after_{}", k)] = quartiles_json(quartiles(at[k]));
      }
      methods[m] = jm;
      const Quartiles qt = quartiles(trials);
      const Quartiles qp = quartiles(perf);
      io::CsvRow row;
      row.add(c.name).quoted(c.label).add(c.slope_deg).add(m).add(trials.size());
      row.add(qt.median).add(qt.q25).add(qt.q75).fixed(qp.median, 4).fixed(qp.q25, 4);
      row.fixed(qp.q75, 4).fixed(reference, 4).add(beats).fixed(median(time_s), 1);
      table.write(row);
    }
    jc["methods"] = methods;
    conditions.push_back(jc);
  }
  s["conditions"] = conditions;
  summary_csv = table.text();

  // pooled over conditions, per method (the knock-outs figure)
  if (!plan.checkpoints.empty()) {
    Json pooled;
    std::map<std::string, std::map<int, std::vector<double>>> at;
    for (const CellResult& r : rows) {
      for (int k : plan.checkpoints) {
        at[r.method][k].push_back(performance_after(r, k));
      }
    }
    for (const std::string& m : plan.methods) {
      if (at[m].empty()) {
        continue;
      }
      Json jm;
      for (int k : plan.checkpoints) {
        const Quartiles q = quartiles(at[m][k]);
        jm[fmt::format("median_after_{}", k)] = q.median;
        jm[fmt::format("q25_after_{}", k)] = q.q25;
        jm[fmt::format("q75_after_{}", k)] = q.q75;
        if (m != plan.baseline && !at[plan.baseline].empty()) {
          const RankSumResult w = rank_sum_test(at[plan.baseline][k], at[m][k]);
          jm[fmt::format("p_vs_{}_after_{}", plan.baseline, k)] = w.p_value;
        }
      }
      jm["n"] = at[m][plan.checkpoints.front()].size();
      pooled[m] = jm;
    }
    // the reference gait, pooled the same way (one value per condition and replicate)
    std::vector<double> ref;
    for (const CellResult& r : rows) {
      if (r.method == plan.methods.front()) {
        ref.push_back(r.reference);
      }
    }
    if (!ref.empty()) {
      s["reference_median"] = median(ref);
    }
    s["methods"] = pooled;
    s["baseline"] = plan.baseline;
  }
  return s;
}

}  // namespace

HexapodSummary summarise(const Plan& plan, const std::vector<CellResult>& rows,
                         const std::vector<std::string>& map_paths) {
  HexapodSummary out;
  out.json = summary_json(plan, rows, map_paths, out.csv);
  out.json["claims"] = claims(plan, out.json);
  return out;
}

Json claims(const Plan& plan, const Json& s) {
  Json out = Json::array();
  auto add = [&](const std::string& claim, const std::string& ours, bool agrees) {
    Json c;
    c["paper"] = claim;
    c["ours"] = ours;
    c["agrees"] = agrees;
    out.push_back(c);
  };
  if (plan.name == "damage" || plan.name == "slopes") {
    int beaten = 0;
    int total = 0;
    int quick = 0;
    double worst_trials = 0.0;
    std::string missed;
    for (const Json& c : s["conditions"]) {
      if (!c["methods"].contains("ite")) {
        continue;
      }
      const Json& m = c["methods"]["ite"];
      ++total;
      const bool beats = m["performance"]["median"].get<double>() > m["reference"].get<double>();
      beaten += beats ? 1 : 0;
      if (!beats) {
        missed += fmt::format("{}{}", missed.empty() ? "" : ", ", c["label"].get<std::string>());
      }
      const double t = m["trials"]["median"].get<double>();
      quick += t <= 15.0 ? 1 : 0;
      worst_trials = std::max(worst_trials, t);
    }
    add("IT&E finds a compensatory behaviour in about 10-15 trials or fewer",
        fmt::format("median trials <= 15 under {} of {} conditions (largest median {:g})", quick,
                    total, worst_trials),
        quick == total);
    add(plan.name == "damage"
            ? "the gaits found beat the reference gait under every condition, intact included (Fig. 3)"
            : "IT&E beats the reference gait on every slope, intact and damaged (ED Fig. 3)",
        fmt::format("median IT&E performance above the reference gait's under {} of {} "
                    "conditions{}",
                    beaten, total, missed.empty() ? "" : " (not: " + missed + ")"),
        beaten == total);
  }
  if (plan.name == "descriptors" && s.contains("methods")) {
    const double ref = s.value("reference_median", 0.0);
    int above = 0;
    int total = 0;
    std::string below;
    const int last = plan.checkpoints.back();
    for (const auto& [name, m] : s["methods"].items()) {
      ++total;
      const double v = m[fmt::format("median_after_{}", last)].get<double>();
      if (v > ref) {
        ++above;
      } else {
        below += fmt::format("{}{}", below.empty() ? "" : ", ", name);
      }
    }
    add(fmt::format("IT&E adapts with every alternative descriptor (ED Fig. 4): after {} trials "
                    "the gaits found beat the reference gait",
                    last),
        fmt::format("median above the reference gait's ({:.2f} m) with {} of {} descriptors{}",
                    ref, above, total, below.empty() ? "" : " (not: " + below + ")"),
        above == total);
  }
  if (plan.name == "knockouts") {
    const Json& methods = s["methods"];
    for (int k : plan.checkpoints) {
      if (!methods.contains("ite")) {
        break;
      }
      const double ite = methods["ite"][fmt::format("median_after_{}", k)].get<double>();
      for (const auto& [name, m] : methods.items()) {
        if (name == "ite") {
          continue;
        }
        const double other = m[fmt::format("median_after_{}", k)].get<double>();
        const double p = m[fmt::format("p_vs_ite_after_{}", k)].get<double>();
        add(fmt::format("after {} trials, IT&E performs better than {} (ED Fig. 2; p < 0.05)", k,
                        name),
            fmt::format("median {:.2f} m vs {:.2f} m, Wilcoxon rank-sum p = {:.3g} (n = {})", ite,
                        other, p, m["n"].get<int>()),
            ite > other && p < 0.05);
      }
    }
  }
  return out;
}

}  // namespace ite::experiments
