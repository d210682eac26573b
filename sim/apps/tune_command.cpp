#include "tune_command.hpp"

#include <CLI/CLI.hpp>
#include <sys/wait.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <nlopt.hpp>
#include <optional>
#include <sstream>

#include "batch_command.hpp"
#include "cli_checks.hpp"
#include "colav/core/params.hpp"
#include "colav/sim/output_file.hpp"
#include "colav/sim/report.hpp"
#include "colav/sim/runner.hpp"
#include "colav/sim/simulated_drive.hpp"
#include "help_examples.hpp"
#include "scenario_setup.hpp"

namespace colav::sim {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// The most evaluations a tune makes (each one is a batch of every scenario).
constexpr int kMaxBudget = 100000;
/// The share of the budget the global search spends before the local one polishes its best.
constexpr double kGlobalShare = 0.6;
/// The local search's first step, as a share of each parameter's range.
constexpr double kLocalStep = 0.1;
/// NLopt's own limit of calls, per evaluation of the budget: only repeats go beyond it.
constexpr int kRepeatsPerEvaluation = 20;
constexpr const char* kMethod = "NLopt GN_CRS2_LM (global), then LN_SBPLX (local)";

std::string shortest(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::optional<double> readFinite(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::string shellQuoted(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// One searched parameter: its row of the table and the range searched (within the table's).
struct Axis {
  const core::ParamSpec* spec = nullptr;
  double lo = 0.0, hi = 0.0;
  bool whole = false;  ///< an integer parameter: searched as a real, rounded when applied
  std::string note;    ///< how the table's range capped the one asked for
};

Result<Axis> parseVary(const std::string& text) {
  const std::string what = "--vary '" + text + "'";
  const size_t eq = text.find('=');
  const size_t colon = text.find(':', eq == std::string::npos ? 0 : eq);
  if (eq == std::string::npos || colon == std::string::npos) {
    return Error{what + ": expected NAME=LO:HI (e.g. k_v=0.1:1)"};
  }
  const std::string name = text.substr(0, eq);
  const core::ParamSpec* spec = core::findParam(name);
  if (spec == nullptr) {
    return Error{what + ": unknown parameter '" + name + "' (colav-sim params --reference)"};
  }
  if (spec->kind != core::ParamKind::kReal && spec->kind != core::ParamKind::kInt) {
    return Error{what + ": '" + name + "' is not a number (only numeric parameters are searched)"};
  }
  const auto lo = readFinite(text.substr(eq + 1, colon - eq - 1));
  const auto hi = readFinite(text.substr(colon + 1));
  if (!lo || !hi) return Error{what + ": LO and HI must be finite numbers"};
  if (!(*lo < *hi)) return Error{what + ": LO must be below HI"};
  Axis a{spec, std::max(*lo, spec->min), std::min(*hi, spec->max),
         spec->kind == core::ParamKind::kInt, {}};
  if (a.lo != *lo || a.hi != *hi) {
    a.note = name + ": searching [" + shortest(a.lo) + ", " + shortest(a.hi) +
             "] (the parameter table's range [" + shortest(spec->min) + ", " +
             shortest(spec->max) + "] caps the one asked for)";
  }
  if (!(a.lo < a.hi) || (a.whole && std::ceil(a.lo) >= std::floor(a.hi))) {
    return Error{what + ": nothing to search within the parameter table's range [" +
                 shortest(spec->min) + ", " + shortest(spec->max) + "] of '" + name + "'"};
  }
  return a;
}

using Objective = TuneObjective;
using Figures = TuneFigures;

Result<Objective> parseObjective(const std::string& name) {
  if (name == "barn") return Objective::kBarn;
  if (name == "barn2022") return Objective::kBarn2022;
  if (name == "time") return Objective::kTime;
  return Error{"--objective '" + name + "': expected barn, barn2022 or time"};
}

std::string describe(Objective o) {
  switch (o) {
    case Objective::kBarn:
      return "mean BARN score (2024: t_opt / clip(t, 2 t_opt, 8 t_opt)), higher is better";
    case Objective::kBarn2022:
      return "mean BARN score (2022: t_opt / clip(t, 4 t_opt, 8 t_opt)), higher is better";
    case Objective::kTime:
      break;
  }
  return "mean drive time (s), lower is better";
}

/// One line of the tune's log (evaluations.jsonl), which is also its state.
struct Evaluation {
  int index = 0;  ///< 1-based
  std::string phase;
  std::vector<double> u;       ///< the point searched, each parameter's range mapped to [0, 1]
  std::vector<double> values;  ///< the parameters' values applied
  Figures figures;
  std::string note;  ///< why the set was not driven (parameters refused)
  double wall_s = 0.0;
};

nlohmann::ordered_json toJson(const Evaluation& e, const std::vector<Axis>& axes, int best) {
  nlohmann::ordered_json j;
  j["evaluation"] = e.index;
  j["phase"] = e.phase;
  nlohmann::ordered_json values = nlohmann::ordered_json::object();
  for (size_t i = 0; i < axes.size(); ++i) {
    values[std::string(axes[i].spec->name)] = e.values[i];
  }
  j["params"] = values;
  j["objective"] = e.figures.objective;
  j["feasible"] = e.figures.feasible();
  j["runs"] = e.figures.runs;
  j["met"] = e.figures.met;
  j["collisions"] = e.figures.collisions;
  j["failed"] = e.figures.failed;
  j["cost"] = e.figures.cost;
  j["best_evaluation"] = best;
  j["wall_s"] = e.wall_s;
  j["u"] = e.u;
  if (!e.note.empty()) j["note"] = e.note;
  return j;
}

Result<Evaluation> evaluationFromJson(const std::string& line, size_t n) {
  const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
  Evaluation e;
  try {
    if (j.is_discarded()) return Error{"not a line of JSON"};
    e.index = j.at("evaluation").get<int>();
    e.phase = j.at("phase").get<std::string>();
    e.u = j.at("u").get<std::vector<double>>();
    for (const auto& [k, v] : j.at("params").items()) e.values.push_back(v.get<double>());
    e.figures.objective = j.at("objective").get<double>();
    e.figures.runs = j.at("runs").get<int>();
    e.figures.met = j.at("met").get<int>();
    e.figures.collisions = j.at("collisions").get<int>();
    e.figures.failed = j.at("failed").get<int>();
    e.figures.cost = j.at("cost").get<double>();
    e.wall_s = j.at("wall_s").get<double>();
    if (j.contains("note")) e.note = j.at("note").get<std::string>();
  } catch (const nlohmann::json::exception& ex) {
    return Error{std::string("not an evaluation: ") + ex.what()};
  }
  if (e.u.size() != n || e.values.size() != n) return Error{"not of this tune's parameters"};
  return e;
}

std::string minutes(double s) {
  char buf[32];
  if (s < 60) {
    std::snprintf(buf, sizeof buf, "%.0f s", s);
  } else {
    std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  }
  return buf;
}

/// The plot of the best objective against the evaluations (and each evaluation's own), as SVG.
std::string progressSvg(const std::vector<Evaluation>& evals, Objective objective,
                        const std::string& title) {
  constexpr double kW = 720, kH = 420, kLeft = 70, kRight = 20, kTop = 40, kBottom = 50;
  const bool lower_better = objective == Objective::kTime;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& e : evals) {
    if (!e.figures.feasible()) continue;
    lo = std::min(lo, e.figures.objective);
    hi = std::max(hi, e.figures.objective);
  }
  if (!std::isfinite(lo)) lo = 0.0, hi = 1.0;
  if (hi - lo < 1e-9)
    lo -= 0.05 * std::max(1e-3, std::abs(lo)), hi += 0.05 * std::max(1e-3, std::abs(hi));
  const double pad = 0.05 * (hi - lo);
  lo -= pad;
  hi += pad;
  const size_t n = std::max<size_t>(2, evals.size());
  const auto px = [&](double i) { return kLeft + (i - 1) / (n - 1.0) * (kW - kLeft - kRight); };
  const auto py = [&](double v) { return kTop + (hi - v) / (hi - lo) * (kH - kTop - kBottom); };
  std::ostringstream s;
  s.precision(6);
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << kW << "\" height=\"" << kH
    << "\" viewBox=\"0 0 " << kW << ' ' << kH << "\" font-family=\"DejaVu Sans, sans-serif\" "
    << "font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  s << "<text x=\"" << kW / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">" << title
    << "</text>\n";
  s << "<g stroke=\"#888\" stroke-width=\"1\">\n<line x1=\"" << kLeft << "\" y1=\"" << kH - kBottom
    << "\" x2=\"" << kW - kRight << "\" y2=\"" << kH - kBottom << "\"/>\n<line x1=\"" << kLeft
    << "\" y1=\"" << kTop << "\" x2=\"" << kLeft << "\" y2=\"" << kH - kBottom << "\"/>\n</g>\n";
  for (int t = 0; t <= 4; ++t) {
    const double v = lo + (hi - lo) * t / 4.0;
    s << "<text x=\"" << kLeft - 6 << "\" y=\"" << py(v) + 4 << "\" text-anchor=\"end\">" << v
      << "</text>\n";
    const double i = 1 + (n - 1.0) * t / 4.0;
    s << "<text x=\"" << px(i) << "\" y=\"" << kH - kBottom + 18 << "\" text-anchor=\"middle\">"
      << std::lround(i) << "</text>\n";
  }
  s << "<text x=\"" << (kLeft + kW - kRight) / 2 << "\" y=\"" << kH - 12
    << "\" text-anchor=\"middle\">evaluations</text>\n";
  s << "<text transform=\"translate(16 " << (kTop + kH - kBottom) / 2
    << ") rotate(-90)\" text-anchor=\"middle\">"
    << (lower_better ? "mean time (s)" : "mean score") << "</text>\n";
  // Each evaluation: a dot when every run was as expected without a collision, a red cross on
  // the axis when not (it does not count).
  std::string best_line;
  std::optional<double> best;
  for (const auto& e : evals) {
    const double x = px(e.index);
    if (e.figures.feasible()) {
      s << "<circle cx=\"" << x << "\" cy=\"" << py(e.figures.objective)
        << "\" r=\"3\" fill=\"#9ab\"/>\n";
      if (!best || (lower_better ? e.figures.objective < *best : e.figures.objective > *best)) {
        best = e.figures.objective;
      }
    } else {
      const double y = kH - kBottom - 6;
      s << "<path d=\"M" << x - 3 << ' ' << y - 3 << "l6 6m0 -6l-6 6\" stroke=\"#c33\"/>\n";
    }
    if (best) {
      std::ostringstream p;
      p.precision(6);
      p << x << ',' << py(*best) << ' ';
      best_line += p.str();
    }
  }
  if (!best_line.empty()) {
    s << "<polyline fill=\"none\" stroke=\"#1565c0\" stroke-width=\"2\" points=\"" << best_line
      << "\"/>\n";
  }
  s << "<text x=\"" << kW - kRight << "\" y=\"" << kTop - 6
    << "\" text-anchor=\"end\" fill=\"#1565c0\">best so far</text>\n</svg>\n";
  return s.str();
}

/// The tune: the scenarios read once, NLopt asking for points, each point one batch.
class Tuner {
 public:
  Tuner(const TuneOptions& o, std::vector<Axis> axes, Objective objective,
        std::vector<RunSetup> setups)
      : o_(o), axes_(std::move(axes)), objective_(objective), setups_(std::move(setups)) {
    for (const auto& s : setups_) longest_s_ = std::max(longest_s_, s.scenario.duration_s);
    threads_ = batchThreads(o_.jobs, setups_.size());
  }

  /// The configuration that makes a tune what it is (its state must be of the same one).
  nlohmann::ordered_json config() const {
    nlohmann::ordered_json j;
    j["colav_tune"] = 1;
    std::vector<std::string> scenarios;
    for (const auto& s : o_.scenarios) scenarios.push_back(s.string());
    j["scenarios"] = scenarios;
    nlohmann::ordered_json vary = nlohmann::ordered_json::array();
    for (const auto& a : axes_)
      vary.push_back({{"name", a.spec->name}, {"lo", a.lo}, {"hi", a.hi}});
    j["vary"] = vary;
    j["params"] = o_.params.string();
    j["path_lengths"] = o_.path_lengths.string();
    j["objective"] = o_.objective;
    j["seed"] = o_.seed;
    j["budget"] = o_.budget;
    j["method"] = kMethod;
    return j;
  }

  /// Reads the state of an earlier (interrupted) tune of this configuration, or starts one.
  Status open() {
    std::error_code ec;
    fs::create_directories(o_.out, ec);
    if (ec) return Error{o_.out.string() + ": cannot create the tune's folder: " + ec.message()};
    const fs::path config_file = o_.out / "tune.json";
    const fs::path log_file = o_.out / "evaluations.jsonl";
    if (fs::exists(config_file)) {
      std::ifstream in(config_file);
      const nlohmann::ordered_json was = nlohmann::ordered_json::parse(in, nullptr, false);
      const nlohmann::ordered_json now = config();
      if (was.is_discarded() || !was.is_object()) {
        return Error{config_file.string() +
                     ": not a tune's state (remove it, or use another --out)"};
      }
      for (const auto& [key, value] : now.items()) {
        if (!was.contains(key) || was[key] != value) {
          return Error{o_.out.string() + " holds a tune with another " + key + " (" +
                       (was.contains(key) ? was[key].dump() : "none") + ", now " + value.dump() +
                       "): use another --out, or remove it to start afresh"};
        }
      }
      std::ifstream log(log_file);
      std::string line;
      int n = 0;
      while (std::getline(log, line)) {
        ++n;
        if (line.empty()) continue;
        auto e = evaluationFromJson(line, axes_.size());
        if (!e) {
          if (log.peek() == EOF) break;  // the last line of a tune killed mid-write
          return Error{log_file.string() + ":" + std::to_string(n) + ": " + e.error().message};
        }
        replay_.push_back(std::move(e.value()));
      }
    } else if (fs::exists(log_file)) {
      return Error{log_file.string() + " is there without tune.json: not this tune's state"};
    } else if (Status st = writeOutput(config_file, config().dump(2) + "\n", "the tune's state");
               !st) {
      return st;
    }
    // The log rewritten with the lines read (a cut last line dropped), then appended to.
    std::string text;
    for (const auto& e : replay_) text += toJson(e, axes_, 0).dump() + "\n";
    if (!replay_.empty()) {
      // Recompute each line's best as it is appended below; keep the stored lines as they were.
      std::ifstream again(log_file);
      text.clear();
      std::string line;
      for (size_t i = 0; i < replay_.size() && std::getline(again, line); ++i) text += line + "\n";
    }
    if (Status st = writeOutput(log_file, text, "the tune's log"); !st) return st;
    log_.open(log_file, std::ios::app);
    if (!log_) return Error{log_file.string() + ": cannot append to the tune's log"};
    if (!replay_.empty() && !o_.quiet) {
      std::fprintf(stderr, "colav-sim tune: resuming: %zu of %d evaluations done in %s\n",
                   replay_.size(), o_.budget, log_file.string().c_str());
    }
    return {};
  }

  /// The whole search: the base, the global search, the local one.
  Status run(const std::vector<double>& u0) {
    start_ = Clock::now();
    nlopt::srand(static_cast<unsigned long>(o_.seed));
    const size_t n = axes_.size();
    if (Status st = guarded([&] { evaluate(u0, "base"); }); !st) return st;
    const int global_budget =
        std::max(0, static_cast<int>(std::lround(kGlobalShare * (o_.budget - 1))));
    if (global_budget > 0 && evaluations_.size() < static_cast<size_t>(o_.budget)) {
      nlopt::opt global(nlopt::GN_CRS2_LM, static_cast<unsigned>(n));
      global.set_lower_bounds(0.0);
      global.set_upper_bounds(1.0);
      global.set_min_objective(&Tuner::callGlobal, this);
      // NLopt counts its calls, repeats of a point (answered without a drive) too: the phase
      // ends on its count of evaluations instead, NLopt's own limit only bounds the repeats.
      phase_limit_ = 1 + global_budget;
      global.set_maxeval(kRepeatsPerEvaluation * o_.budget);
      global.set_population(static_cast<unsigned>(
          std::min<int>(10 * (static_cast<int>(n) + 1),
                        std::max<int>(static_cast<int>(n) + 2, global_budget / 2))));
      std::vector<double> u = u0;
      if (Status st = optimize(global, u); !st) return st;
    }
    const int left = o_.budget - static_cast<int>(evaluations_.size());
    if (left > 0) {
      nlopt::opt local(nlopt::LN_SBPLX, static_cast<unsigned>(n));
      local.set_lower_bounds(0.0);
      local.set_upper_bounds(1.0);
      local.set_min_objective(&Tuner::callLocal, this);
      phase_limit_ = o_.budget;
      local.set_maxeval(kRepeatsPerEvaluation * o_.budget);
      local.set_xtol_abs(1e-4);
      local.set_initial_step(kLocalStep);
      std::vector<double> u = evaluations_[best_].u;
      if (Status st = optimize(local, u); !st) return st;
    }
    return {};
  }

  const std::vector<Evaluation>& evaluations() const { return evaluations_; }
  const Evaluation& best() const { return evaluations_[best_]; }
  const std::vector<Axis>& axes() const { return axes_; }
  int threads() const { return threads_; }

  /// The --set texts of a point's values.
  std::vector<std::string> sets(const std::vector<double>& values) const {
    std::vector<std::string> out;
    for (size_t i = 0; i < axes_.size(); ++i) {
      out.push_back(std::string(axes_[i].spec->name) + "=" + shortest(values[i]));
    }
    return out;
  }

  /// Drives `setups` with the values applied (here on the worker pool, or by the runner): the
  /// reports, or why the values were refused (in `note`).
  Result<std::vector<RunReport>> drive(const std::vector<RunSetup>& setups,
                                       const std::vector<fs::path>& files,
                                       const std::vector<double>& values, std::string& note) {
    std::vector<core::Params> params;
    for (const auto& s : setups) {
      core::Params p = s.params;
      for (size_t i = 0; i < axes_.size(); ++i) {
        if (Status st = core::setParamValue(p, *axes_[i].spec, values[i]); !st) {
          note = st.error().message;
        }
      }
      if (Status st = core::validate(p); note.empty() && !st) note = st.error().message;
      if (Status st = checkParamsAgainstRobot(p, s.scenario.robot); note.empty() && !st) {
        note = s.scenario.name + ": " + st.error().message;
      }
      params.push_back(p);
    }
    if (!note.empty()) return std::vector<RunReport>{};
    const std::vector<std::string> swept = sets(values);
    if (!o_.runner.empty()) return runElsewhere(files, swept);
    std::vector<RunReport> reports(setups.size());
    runPool(
        setups.size(), batchThreads(o_.jobs, setups.size()),
        [&](size_t j) { return runScenario(setups[j].scenario, params[j]); },
        [&](size_t j, RunReport&& r) {
          r.swept = swept;
          reports[j] = std::move(r);
        });
    return reports;
  }

  Figures figures(const std::vector<RunReport>& reports, size_t runs, const std::string& note) {
    if (!note.empty()) {  // refused: as if every run failed (no collision: nothing was driven)
      Figures f;
      f.runs = static_cast<int>(runs);
      f.failed = f.runs;
      f.cost = 2.0 * f.failed + 1.0;
      return f;
    }
    return tuneFigures(reports, objective_, longest_s_);
  }

  Objective objective() const { return objective_; }
  double longest() const { return longest_s_; }

 private:
  static double callGlobal(const std::vector<double>& u, std::vector<double>&, void* self) {
    return static_cast<Tuner*>(self)->callback(u, "global");
  }
  static double callLocal(const std::vector<double>& u, std::vector<double>&, void* self) {
    return static_cast<Tuner*>(self)->callback(u, "local");
  }

  double callback(const std::vector<double>& u, const char* phase) {
    try {
      return evaluate(u, phase);
    } catch (const nlopt::forced_stop&) {
      throw;  // the phase's evaluations are done
    } catch (const std::exception& e) {
      failure_ = e.what();
      throw nlopt::forced_stop();
    }
  }

  template <typename F>
  Status guarded(F&& f) {
    try {
      f();
    } catch (const std::exception& e) {
      return Error{e.what()};
    }
    return {};
  }

  Status optimize(nlopt::opt& opt, std::vector<double>& u) {
    double f = 0.0;
    try {
      opt.optimize(u, f);
    } catch (const nlopt::forced_stop&) {
    } catch (const nlopt::roundoff_limited&) {
    } catch (const std::exception& e) {
      if (failure_.empty()) failure_ = std::string("NLopt: ") + e.what();
    }
    if (!failure_.empty()) return Error{failure_};
    return {};
  }

  /// One evaluation: from the log of an earlier run of this tune when it has it, else driven.
  double evaluate(const std::vector<double>& u, const std::string& phase) {
    std::vector<double> values(u.size());
    for (size_t i = 0; i < u.size(); ++i) {
      const Axis& a = axes_[i];
      double v = a.lo + std::clamp(u[i], 0.0, 1.0) * (a.hi - a.lo);
      if (a.whole) v = std::clamp(std::round(v), std::ceil(a.lo), std::floor(a.hi));
      values[i] = v;
    }
    // The same values again (an integer rounded alike, a search's repeat): the same figures.
    if (const auto it = seen_.find(values); it != seen_.end()) {
      return evaluations_[it->second].figures.cost;
    }
    if (evaluations_.size() >= std::min<size_t>(phase_limit_, o_.budget)) {
      throw nlopt::forced_stop();
    }
    Evaluation e;
    e.index = static_cast<int>(evaluations_.size()) + 1;
    e.phase = phase;
    e.u = u;
    e.values = values;
    const size_t k = evaluations_.size();
    if (k < replay_.size()) {
      const Evaluation& was = replay_[k];
      if (was.u != u || was.phase != phase) {
        throw std::runtime_error("the log " + (o_.out / "evaluations.jsonl").string() +
                                 " parts from this tune at evaluation " + std::to_string(k + 1) +
                                 ": not this tune's (or another colav's) state; remove it to "
                                 "start afresh");
      }
      e = was;
    } else {
      const auto t0 = Clock::now();
      std::string note;
      auto reports = drive(setups_, o_.scenarios, values, note);
      if (!reports) throw std::runtime_error(reports.error().message);
      e.note = note;
      e.figures = figures(reports.value(), setups_.size(), note);
      e.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
      ++driven_;
      driven_s_ += e.wall_s;
      const bool better = evaluations_.empty() || e.figures.cost < best().figures.cost;
      if (better && note.empty()) {
        std::string text;
        for (const auto& r : reports.value()) text += sim::toJson(r) + "\n";
        if (Status st = writeOutput(o_.out / "best.jsonl", text, "the best set's report"); !st) {
          throw std::runtime_error(st.error().message);
        }
      }
    }
    evaluations_.push_back(e);
    seen_.emplace(values, k);
    if (k == 0 || e.figures.cost < evaluations_[best_].figures.cost) best_ = k;
    if (k >= replay_.size()) {
      log_ << toJson(e, axes_, evaluations_[best_].index).dump() << std::endl;
      if (!log_)
        throw std::runtime_error((o_.out / "evaluations.jsonl").string() + ": cannot write");
    }
    progress(e);
    return e.figures.cost;
  }

  void progress(const Evaluation& e) const {
    if (o_.quiet) return;
    const Evaluation& b = evaluations_[best_];
    const auto figure = [&](const Figures& f) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "%.4f (%d/%d met, %d coll.)", f.objective, f.met, f.runs,
                    f.collisions);
      return std::string(buf);
    };
    const int left = o_.budget - static_cast<int>(evaluations_.size());
    const double per = driven_ > 0 ? driven_s_ / driven_ : 0.0;
    std::fprintf(stderr, "tune %3d/%d %-6s %s%s  best %s #%d  %s  left ~%s\n", e.index, o_.budget,
                 e.phase.c_str(), figure(e.figures).c_str(),
                 e.note.empty() ? "" : (" refused: " + e.note).c_str(), figure(b.figures).c_str(),
                 b.index,
                 minutes(std::chrono::duration<double>(Clock::now() - start_).count()).c_str(),
                 minutes(per * left).c_str());
  }

  /// An evaluation's batch run by the runner: RUNNER --report FILE -- SCENARIOS... [options].
  Result<std::vector<RunReport>> runElsewhere(const std::vector<fs::path>& files,
                                              const std::vector<std::string>& swept) {
    const fs::path report = fs::absolute(o_.out / "runner-report.jsonl");
    std::error_code ec;
    fs::remove(report, ec);
    std::string cmd = o_.runner + " --report " + shellQuoted(report.string()) + " --";
    for (const auto& f : files) cmd += " " + shellQuoted(f.string());
    if (!o_.params.empty()) cmd += " --params " + shellQuoted(o_.params.string());
    if (!o_.path_lengths.empty()) cmd += " --path-lengths " + shellQuoted(o_.path_lengths.string());
    for (const auto& s : swept) cmd += " --set " + shellQuoted(s);
    cmd += " >> " + shellQuoted((o_.out / "runner.log").string()) + " 2>&1";
    const int status = std::system(cmd.c_str());
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (code != 0 && code != 1) {
      return Error{"the runner failed (exit " + std::to_string(code) + "; see " +
                   (o_.out / "runner.log").string() + "): " + cmd};
    }
    std::ifstream in(report);
    std::map<int, RunReport> by_run;
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      auto r = runReportFromJson(line);
      const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
      if (!r || !j.contains("run")) return Error{report.string() + ": not a batch's report"};
      by_run[j["run"].get<int>()] = std::move(r.value());
    }
    if (by_run.size() != files.size()) {
      return Error{"the runner reported " + std::to_string(by_run.size()) + " runs of " +
                   std::to_string(files.size()) + " (see " + (o_.out / "runner.log").string() +
                   ")"};
    }
    std::vector<RunReport> out;
    for (auto& [i, r] : by_run) out.push_back(std::move(r));
    return out;
  }

  const TuneOptions& o_;
  std::vector<Axis> axes_;
  Objective objective_;
  std::vector<RunSetup> setups_;
  double longest_s_ = 1.0;
  int threads_ = 1;
  std::vector<Evaluation> replay_;
  std::vector<Evaluation> evaluations_;
  std::map<std::vector<double>, size_t> seen_;
  size_t best_ = 0;
  size_t phase_limit_ = 1;  ///< the evaluations the phase running may reach
  std::ofstream log_;
  std::string failure_;
  Clock::time_point start_;
  int driven_ = 0;
  double driven_s_ = 0.0;
};

/// The scenarios read with the base's parameters; for a BARN objective each needs its reference
/// path length.
Result<std::vector<RunSetup>> loadSetups(const std::vector<fs::path>& files, const TuneOptions& o,
                                         Objective objective, const std::string& what) {
  std::vector<RunSetup> setups;
  std::string problems;
  for (const auto& f : files) {
    auto s = loadRunSetup(f, ParamOptions{o.params, {}}, o.path_lengths);
    if (!s) {
      problems += (problems.empty() ? "" : "\n") + s.error().message;
      continue;
    }
    if (objective != Objective::kTime && !s->scenario.reference_path_length_m) {
      problems += (problems.empty() ? "" : "\n") + f.string() + ": no reference path length for "
                  "the BARN score (" + what + "): give --path-lengths FILE, or --objective time";
      continue;
    }
    setups.push_back(std::move(s.value()));
  }
  if (!problems.empty()) return Error{problems};
  return setups;
}

std::string figureText(const Figures& f, Objective o) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s %.4f, %d/%d as expected, %d collision(s)",
                o == Objective::kTime ? "mean time" : "mean score", f.objective, f.met, f.runs,
                f.collisions);
  return buf;
}

}  // namespace

TuneFigures tuneFigures(const std::vector<RunReport>& reports, TuneObjective objective,
                        double longest_s) {
  TuneFigures f;
  double sum = 0.0;
  for (const RunReport& r : reports) {
    ++f.runs;
    f.met += r.metExpectation() ? 1 : 0;
    if (r.collided) {
      ++f.collisions;
    } else if (!r.metExpectation()) {
      ++f.failed;
    }
    switch (objective) {
      case TuneObjective::kBarn:
        sum += r.barnScore(2.0).value_or(0.0);
        break;
      case TuneObjective::kBarn2022:
        sum += r.barnScore(4.0).value_or(0.0);
        break;
      case TuneObjective::kTime:
        sum += r.time_s;
        break;
    }
  }
  const double n = std::max(1, f.runs);
  f.objective = sum / n;
  const double speed = objective == TuneObjective::kTime ? f.objective / longest_s : -f.objective;
  f.cost = 2.0 * f.failed + 2.0 * (n + 1) * f.collisions + speed;
  return f;
}

CLI::App* addTuneCommand(CLI::App& app, TuneOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "tune", "Search parameters for the best objective over scenarios (each evaluation a "
              "batch), with success and zero collisions as constraints");
  cmd->add_option("scenarios", o.scenarios, "Scenario files (YAML) to tune on")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--vary", o.vary,
                  "A parameter to search, NAME=LO:HI (repeatable; the parameter table's range "
                  "caps it)")
      ->required();
  cmd->add_option("--params", o.params, "Parameter file (YAML) to start from (the base)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--budget", o.budget, "Evaluations at most, the base's included")
      ->check(wholeIn(1, kMaxBudget));
  cmd->add_option("-j,--jobs", o.jobs, "Drives at once in an evaluation (default: one per core)")
      ->check(wholeIn(0, kMaxJobs));
  cmd->add_option("--seed", o.seed, "The search's random seed (the same seed, the same tune)")
      ->check(wholeIn(0, std::numeric_limits<int>::max()));
  cmd->add_option("--objective", o.objective,
                  "barn (mean BARN score, default), barn2022 (its 2022 form) or time (mean "
                  "drive time)")
      ->check(CLI::IsMember({"barn", "barn2022", "time"}));
  cmd->add_option("--path-lengths", o.path_lengths,
                  "Reference path lengths for the BARN score (default: path_lengths.txt beside "
                  "each barn_NNN scenario)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--validate", o.validate,
                  "Scenarios not tuned on: the best set is driven on them too, and both figures "
                  "reported")
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--out", o.out,
                  "The tune's folder: best.yaml, evaluations.jsonl, progress.svg, its state "
                  "(default ./tune)");
  cmd->add_option("--runner", o.runner,
                  "Run each evaluation's batch with this command instead of here: it is given "
                  "--report FILE -- SCENARIOS... [batch options] and writes the whole batch's "
                  "report (packaging/slurm/colav-slurm-batch runs it on Slurm)");
  cmd->add_flag("-q,--quiet", o.quiet, "No line per evaluation");
  cmd->footer(
      std::string("The search: ") + kMethod +
      ", on each parameter's range mapped to [0, 1]: the base first, " +
      std::to_string(static_cast<int>(kGlobalShare * 100)) +
      "% of the budget global, the rest local from the best. An evaluation with a collision or "
      "a run not as expected never beats one without, whatever its speed.\n"
      "An interrupted tune resumes where it stopped when run again with the same options and "
      "--out (its evaluations are read back from evaluations.jsonl); the same seed gives the "
      "same tune.\n"
      "Exit status: 0 when a set with every run as expected and no collision was found (and "
      "validated so), 1 when not, 2 for bad input.\n"
      "Examples:\n"
      "  colav-sim tune barn/*.yaml --vary k_v=0.1:1 --vary k_omega=0.1:1 --budget 60 --out t\n"
      "  colav-sim tune " + exampleScenarioFolder() + "/doorway.yaml --objective time --vary "
      "l_sec=0.02:0.1 --budget 10\n"
      "  colav-sim tune barn/*.yaml --vary k_v=0.1:1 --runner 'packaging/slurm/colav-slurm-batch "
      "-n 16'");
  return cmd;
}

int runTuneCommand(const TuneOptions& o) {
  const auto fail = [](const std::string& msg) {
    std::fprintf(stderr, "colav-sim tune: %s\n", msg.c_str());
    return 2;
  };
  std::vector<Axis> axes;
  for (const auto& v : o.vary) {
    auto a = parseVary(v);
    if (!a) return fail(a.error().message);
    for (const auto& b : axes) {
      if (b.spec == a->spec) return fail("--vary: '" + std::string(b.spec->name) + "' twice");
    }
    if (!a->note.empty()) std::fprintf(stderr, "colav-sim tune: %s\n", a->note.c_str());
    axes.push_back(std::move(a.value()));
  }
  const auto parsed_objective = parseObjective(o.objective);
  if (!parsed_objective) return fail(parsed_objective.error().message);
  const Objective objective = parsed_objective.value();
  const auto base = resolveParams(ParamOptions{o.params, {}});
  if (!base) return fail(base.error().message);
  auto setups = loadSetups(o.scenarios, o, objective, "--objective " + o.objective);
  if (!setups) return fail(setups.error().message);
  std::vector<RunSetup> validate;
  Objective validate_objective = objective;
  if (!o.validate.empty()) {
    // Scenarios without reference lengths (DynaBARN's, the suite) validate by their mean time.
    auto v = loadSetups(o.validate, o, Objective::kTime, "");
    if (!v) return fail(v.error().message);
    validate = std::move(v.value());
    for (const auto& setup : validate) {
      if (!setup.scenario.reference_path_length_m) validate_objective = Objective::kTime;
    }
  }
  // The search starts from the base's values (the defaults, or --params), within the ranges.
  std::vector<double> u0;
  for (const auto& a : axes) {
    const double v = core::paramValue(base.value(), *a.spec);
    u0.push_back(std::clamp((v - a.lo) / (a.hi - a.lo), 0.0, 1.0));
  }
  const size_t scenario_count = setups->size();
  Tuner tuner(o, std::move(axes), objective, std::move(setups.value()));
  if (Status st = tuner.open(); !st) return fail(st.error().message);
  if (Status st = tuner.run(u0); !st) return fail(st.error().message);

  const Evaluation& best = tuner.best();
  const Evaluation& start = tuner.evaluations().front();
  const auto& evals = tuner.evaluations();
  std::string validated;
  std::optional<Figures> valid;
  if (!validate.empty()) {
    std::string note;
    auto reports = tuner.drive(validate, o.validate, best.values, note);
    if (!reports) return fail(reports.error().message);
    valid = note.empty() ? tuneFigures(reports.value(), validate_objective, tuner.longest())
                         : tuner.figures(reports.value(), validate.size(), note);
    std::string text;
    for (const auto& r : reports.value()) text += toJson(r) + "\n";
    if (Status st = writeOutput(o.out / "validate.jsonl", text, "the validation's report"); !st) {
      return fail(st.error().message);
    }
    std::vector<SummaryRow> rows{{"validation (best set)", {}}};
    for (const auto& r : reports.value()) rows[0].runs.push_back(&r);
    if (!note.empty()) std::printf("validation: the best set is refused: %s\n", note.c_str());
    std::printf("\n%s", batchSummaryTable(rows).c_str());
    validated = figureText(*valid, validate_objective);
    if (validate_objective != objective) {
      validated += " (by time: not every one has a reference path length)";
    }
  }

  // The best set as a parameter file: the base file's settings, the tuned values over them.
  YAML::Node file = o.params.empty() ? YAML::Node(YAML::NodeType::Map) : YAML::LoadFile(o.params);
  for (size_t i = 0; i < tuner.axes().size(); ++i) {
    file[std::string(tuner.axes()[i].spec->name)] = shortest(best.values[i]);
  }
  YAML::Emitter emitter;
  emitter << file;
  // The scenarios by name, the first few of a long list.
  constexpr size_t kNamed = 12;
  std::string scenarios;
  for (size_t i = 0; i < o.scenarios.size() && i < kNamed; ++i) {
    scenarios += " " + o.scenarios[i].filename().string();
  }
  if (o.scenarios.size() > kNamed) {
    scenarios += " and " + std::to_string(o.scenarios.size() - kNamed) + " more";
  }
  std::string ranges;
  for (const auto& a : tuner.axes()) {
    ranges += (ranges.empty() ? "" : ", ") + std::string(a.spec->name) + " in [" + shortest(a.lo) +
              ", " + shortest(a.hi) + "]";
  }
  std::string header =
      "# Found by colav-sim tune: the best of " + std::to_string(evals.size()) +
      " evaluations (budget " + std::to_string(o.budget) + ", seed " + std::to_string(o.seed) +
      ", " + kMethod + ").\n# Tuned on " + std::to_string(scenario_count) +
      " scenario(s):" + scenarios + "\n# Searched: " + ranges + "; from " +
      (o.params.empty() ? std::string("the defaults") : o.params.string()) +
      "\n# Objective: " + describe(objective) +
      "; every run as expected and no collision are constraints, never traded for speed.\n" +
      "# Reached: " + figureText(best.figures, objective) + " (evaluation " +
      std::to_string(best.index) + "); the base: " + figureText(start.figures, objective) + ".\n" +
      (validated.empty() ? "" : "# Validated on " + std::to_string(validate.size()) +
                                    " scenario(s) it did not see: " + validated + ".\n") +
      "# Everything not named here keeps its value from the scenario or the defaults.\n";
  const std::string title = std::string("colav-sim tune: best ") +
                            (objective == Objective::kTime ? "mean time" : "mean score") +
                            " against evaluations";
  if (Status st = writeOutput(o.out / "best.yaml", header + emitter.c_str() + "\n",
                              "the best parameter file");
      !st) {
    return fail(st.error().message);
  }
  if (Status st = writeOutput(o.out / "progress.svg", progressSvg(evals, objective, title),
                              "the plot");
      !st) {
    return fail(st.error().message);
  }

  std::printf("tuned on %zu scenario(s): %s (evaluation %d of %zu; the base: %.4f)\n",
              scenario_count, figureText(best.figures, objective).c_str(), best.index,
              evals.size(), start.figures.objective);
  if (!validated.empty()) {
    std::printf("validated on %zu unseen scenario(s): %s\n", validate.size(), validated.c_str());
  }
  std::printf("best set: %s -> %s\n", sweepLabel(tuner.sets(best.values)).c_str(),
              (o.out / "best.yaml").string().c_str());
  const bool ok = best.figures.feasible() && (!valid || valid->feasible());
  return ok ? 0 : 1;
}

}  // namespace colav::sim
