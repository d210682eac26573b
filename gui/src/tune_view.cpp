#include "tune_view.hpp"

#include <QChart>
#include <QChartView>
#include <QLabel>
#include <QLegend>
#include <QLineSeries>
#include <QScatterSeries>
#include <QVBoxLayout>
#include <QValueAxis>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include "colav/io/read_file.hpp"
#include "plots_panel.hpp"

namespace colav::gui {
namespace {

// The tune's own files are small; these bound what a stray folder can make the studio read.
constexpr std::uintmax_t kMaxEvaluationsBytes = 64 * io::kMiB;
constexpr std::uintmax_t kMaxTuneJsonBytes = 16 * io::kMiB;
constexpr int kXTicks = 8, kYTicks = 5;

/// One line of evaluations.jsonl, or what is wrong with it.
Result<TuneEvaluation> evaluationFrom(const std::string& line) {
  const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
  if (j.is_discarded()) return Error{"not a line of JSON"};
  if (!j.is_object()) return Error{"not a JSON object"};
  const auto field = [&j](const char* name) -> const nlohmann::json* {
    const auto it = j.find(name);
    return it == j.end() ? nullptr : &*it;
  };
  const auto whole = [&](const char* name, int& out) -> Status {
    const nlohmann::json* v = field(name);
    if (v == nullptr) return Error{std::string("no \"") + name + "\""};
    if (!v->is_number_integer())
      return Error{std::string("\"") + name + "\" is not a whole number"};
    out = v->get<int>();
    return {};
  };
  TuneEvaluation e;
  for (auto [name, out] :
       {std::pair{"evaluation", &e.index}, std::pair{"best_evaluation", &e.best_evaluation},
        std::pair{"runs", &e.runs}, std::pair{"met", &e.met},
        std::pair{"collisions", &e.collisions}}) {
    if (Status st = whole(name, *out); !st) return st.error();
  }
  if (e.index < 1) return Error{"\"evaluation\" is not 1 or more"};
  if (const nlohmann::json* v = field("phase"); v != nullptr && v->is_string())
    e.phase = v->get<std::string>();
  const nlohmann::json* objective = field("objective");
  if (objective == nullptr) return Error{"no \"objective\""};
  if (objective->is_number()) {
    if (const double o = objective->get<double>(); std::isfinite(o)) e.objective = o;
  } else if (!objective->is_null()) {  // null: a set not driven (NaN in the tune)
    return Error{"\"objective\" is not a number"};
  }
  const nlohmann::json* feasible = field("feasible");
  if (feasible == nullptr || !feasible->is_boolean())
    return Error{"\"feasible\" is not true or false"};
  e.feasible = feasible->get<bool>();
  const nlohmann::json* params = field("params");
  if (params == nullptr || !params->is_object()) return Error{"\"params\" is not an object"};
  for (const auto& [name, value] : params->items()) {
    if (!value.is_number()) return Error{"\"params\": " + name + " is not a number"};
    e.params.emplace_back(name, value.get<double>());
  }
  return e;
}

/// The y axis's title (short: the plot is low) and which way is better.
QString objectiveTitle(const std::string& objective) {
  if (objective == "time") return QObject::tr("time [s]");
  if (objective == "barn" || objective == "barn2022") return QObject::tr("BARN score");
  return QObject::tr("objective");
}

QString betterWay(const std::string& objective) {
  if (objective == "time") return QObject::tr("mean drive time, lower is better");
  if (objective == "barn" || objective == "barn2022")
    return QObject::tr("mean BARN score, higher is better");
  return {};
}

}  // namespace

Result<TuneOutput> readTuneOutput(const std::filesystem::path& folder) {
  std::error_code ec;
  if (!std::filesystem::exists(folder, ec)) return Error{folder.string() + ": no such folder"};
  if (!std::filesystem::is_directory(folder, ec)) {
    return Error{folder.string() + ": not a folder; expected the --out folder of colav-sim tune"};
  }
  TuneOutput out;
  out.folder = folder;
  out.best_file = folder / "best.yaml";
  const std::filesystem::path evaluations = folder / "evaluations.jsonl";
  for (const auto& file : {out.best_file, evaluations}) {
    if (!std::filesystem::exists(file, ec)) {
      return Error{folder.string() + ": no " + file.filename().string() +
                   "; not the --out folder of colav-sim tune (best.yaml, evaluations.jsonl)"};
    }
  }
  auto best = io::readRegularFile(out.best_file, "parameter file", io::kMaxParamsBytes);
  if (!best) return best.error();
  {
    std::istringstream in(best.value());
    std::string line;
    while (std::getline(in, line)) {
      if (line.rfind('#', 0) != 0) continue;
      line.erase(0, line.rfind("# ", 0) == 0 ? 2 : 1);
      out.header += (out.header.empty() ? "" : "\n") + line;
    }
  }
  auto text = io::readRegularFile(evaluations, "tune's evaluations file", kMaxEvaluationsBytes);
  if (!text) return text.error();
  std::istringstream in(text.value());
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    auto e = evaluationFrom(line);
    if (!e)
      return Error{evaluations.string() + " line " + std::to_string(n) + ": " + e.error().message};
    out.evaluations.push_back(std::move(e.value()));
  }
  if (out.evaluations.empty()) return Error{evaluations.string() + ": no evaluation in it"};
  const std::filesystem::path tune_json = folder / "tune.json";
  if (std::filesystem::exists(tune_json, ec)) {
    auto t = io::readRegularFile(tune_json, "tune's state file", kMaxTuneJsonBytes);
    if (!t) return t.error();
    const nlohmann::json j = nlohmann::json::parse(t.value(), nullptr, false);
    if (j.is_discarded() || !j.is_object())
      return Error{tune_json.string() + ": not a JSON object"};
    if (const auto it = j.find("objective"); it != j.end() && it->is_string()) {
      out.objective = it->get<std::string>();
    }
  }
  return out;
}

TuneView::TuneView(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(4, 4, 4, 4);
  header_ = new QLabel(this);
  header_->setAccessibleName(tr("Tune header"));
  header_->setWordWrap(true);
  header_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  header_->setTextFormat(Qt::PlainText);
  summary_ = new QLabel(this);
  summary_->setAccessibleName(tr("Tune summary"));
  summary_->setWordWrap(true);
  chart_ = new QChart;
  chart_->setMargins(QMargins(4, 4, 4, 4));
  // Beside the plot, not under it: the panel is low, and the y axis's title needs its height.
  chart_->legend()->setAlignment(Qt::AlignRight);
  feasible_ = new QScatterSeries;
  feasible_->setName(tr("evaluation"));
  feasible_->setMarkerShape(QScatterSeries::MarkerShapeCircle);
  feasible_->setMarkerSize(8.0);
  feasible_->setColor(QColor(0x1f, 0x77, 0xb4));
  feasible_->setBorderColor(QColor(0x1f, 0x77, 0xb4));
  infeasible_ = new QScatterSeries;
  // Short, so the legend stays narrow; the summary line above says what feasible means.
  infeasible_->setName(tr("infeasible"));
  infeasible_->setMarkerShape(QScatterSeries::MarkerShapeStar);
  infeasible_->setMarkerSize(11.0);
  infeasible_->setColor(QColor(0xd6, 0x27, 0x28));
  infeasible_->setBorderColor(QColor(0xd6, 0x27, 0x28));
  best_ = new QLineSeries;
  best_->setName(tr("best so far"));
  QPen pen(QColor(0x2c, 0xa0, 0x2c));
  pen.setWidthF(2.0);
  best_->setPen(pen);
  chart_->addSeries(best_);
  chart_->addSeries(feasible_);
  chart_->addSeries(infeasible_);
  x_ = new QValueAxis;
  x_->setTitleText(tr("evaluation"));
  y_ = new QValueAxis;
  y_->setTitleText(tr("objective"));
  chart_->addAxis(x_, Qt::AlignBottom);
  chart_->addAxis(y_, Qt::AlignLeft);
  for (QAbstractSeries* s :
       std::initializer_list<QAbstractSeries*>{best_, feasible_, infeasible_}) {
    s->attachAxis(x_);
    s->attachAxis(y_);
  }
  view_ = new QChartView(chart_, this);
  view_->setRenderHint(QPainter::Antialiasing);
  view_->setAccessibleName(tr("Tune plot"));
  view_->setMinimumHeight(180);
  layout->addWidget(header_);
  layout->addWidget(summary_);
  layout->addWidget(view_, 1);
}

TuneView::~TuneView() = default;

void TuneView::setTune(const TuneOutput& tune) {
  header_->setText(QString::fromStdString(tune.header));
  header_->setAccessibleDescription(header_->text());
  QList<QPointF> ok, bad, best;
  std::map<int, double> by_index;
  for (const TuneEvaluation& e : tune.evaluations) {
    if (e.objective) by_index[e.index] = *e.objective;
  }
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  int feasible = 0, not_driven = 0;
  for (const TuneEvaluation& e : tune.evaluations) {
    if (!e.objective) {
      ++not_driven;
    } else {
      (e.feasible ? ok : bad).append(QPointF(e.index, *e.objective));
      lo = std::min(lo, *e.objective);
      hi = std::max(hi, *e.objective);
      if (e.feasible) ++feasible;
    }
    // The tune's best so far, as it judged it (feasible first, then the objective).
    if (const auto it = by_index.find(e.best_evaluation); it != by_index.end()) {
      if (!best.isEmpty()) best.append(QPointF(e.index, best.back().y()));  // a step
      best.append(QPointF(e.index, it->second));
    }
  }
  feasible_->replace(ok);
  infeasible_->replace(bad);
  best_->replace(best);
  const int n = static_cast<int>(tune.evaluations.size());
  const int last = tune.evaluations.back().index;
  x_->setRange(0.5, std::max(1, last) + 0.5);
  x_->setTickType(QValueAxis::TicksDynamic);
  x_->setTickAnchor(0.0);
  x_->setTickInterval(std::max(1.0, niceStep(last, kXTicks)));
  x_->setLabelFormat("%.0f");
  if (!std::isfinite(lo)) lo = 0.0, hi = 1.0;
  const double span = std::max(hi - lo, std::max(1e-3, std::abs(hi) * 1e-3));
  const double step = niceStep(span * 1.1, kYTicks);
  const double y_lo = std::floor((lo - 0.05 * span) / step) * step;
  const double y_hi = std::ceil((hi + 0.05 * span) / step) * step;
  y_->setRange(y_lo, y_hi);
  y_->setTickType(QValueAxis::TicksDynamic);
  y_->setTickAnchor(y_lo);
  y_->setTickInterval(step);
  y_->setLabelFormat(QStringLiteral("%.%1f").arg(stepDecimals(step)));
  y_->setTitleText(objectiveTitle(tune.objective));
  QString summary = tr("%1: %2 evaluations, %3 feasible (every run as expected, no collision)")
                        .arg(QString::fromStdString(tune.folder.string()))
                        .arg(n)
                        .arg(feasible);
  if (not_driven > 0) summary += tr(", %1 not driven (parameters refused)").arg(not_driven);
  if (const QString way = betterWay(tune.objective); !way.isEmpty()) summary += "; " + way;
  const TuneEvaluation& final = tune.evaluations.back();
  if (const auto it = by_index.find(final.best_evaluation); it != by_index.end()) {
    summary +=
        tr("; the best: evaluation %1, %2").arg(final.best_evaluation).arg(it->second, 0, 'f', 4);
  }
  summary += tr(". Its parameters are loaded (best.yaml).");
  summary_->setText(summary);
  summary_->setAccessibleDescription(summary);
}

QString TuneView::headerText() const { return header_->text(); }
QString TuneView::summaryText() const { return summary_->text(); }
int TuneView::feasiblePoints() const { return static_cast<int>(feasible_->count()); }
int TuneView::infeasiblePoints() const { return static_cast<int>(infeasible_->count()); }

std::vector<std::pair<double, double>> TuneView::bestLine() const {
  std::vector<std::pair<double, double>> out;
  for (const QPointF& p : best_->points()) out.emplace_back(p.x(), p.y());
  return out;
}

std::pair<double, double> TuneView::yRange() const { return {y_->min(), y_->max()}; }
QString TuneView::yTitle() const { return y_->titleText(); }

}  // namespace colav::gui
