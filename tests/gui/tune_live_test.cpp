// The studio opens a tune's output (best.yaml into the parameters and the drive, the plot of its
// evaluations) and serves its drive live; offscreen.
#include <QAction>
#include <QApplication>
#include <QChartView>
#include <QDockWidget>
#include <QSettings>
#include <QSpinBox>
#include <QStandardPaths>
#include <QTest>
#include <QToolButton>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "colav/io/params_file.hpp"
#include "fixtures/run_program.hpp"
#include "live_panel.hpp"
#include "main_window.hpp"
#include "param_panel.hpp"
#include "tune_view.hpp"

namespace fs = std::filesystem;
using colav::gui::MainWindow;

namespace {

const fs::path kScenarios = fs::path(COLAV_SOURCE_DIR) / "resources" / "scenarios";
const fs::path kBarnTune = fs::path(COLAV_SOURCE_DIR) / "tests" / "gui" / "data" / "tune_barn";

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("colav_gui_tune_" + std::to_string(getpid()));
  fs::create_directories(dir);
  return dir / name;
}

std::vector<std::string> lines(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

void writeLines(const fs::path& file, const std::vector<std::string>& ls) {
  std::ofstream out(file);
  for (const auto& l : ls) out << l << '\n';
}

/// A copy of the BARN tune's folder, to damage.
fs::path copyOfBarnTune(const std::string& name) {
  const fs::path dir = scratch(name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const auto& e : fs::directory_iterator(kBarnTune))
    fs::copy_file(e.path(), dir / e.path().filename());
  return dir;
}

/// The value the parameter panel's box of `name` shows (its text, without the unit).
double shownValue(MainWindow& w, const char* name) {
  auto* box = qobject_cast<QDoubleSpinBox*>(w.paramPanel()->editorFor(name));
  return box != nullptr ? box->value() : std::nan("");
}

}  // namespace

class TuneLiveTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    QStandardPaths::setTestModeEnabled(true);
    QSettings().clear();
  }
  void cleanupTestCase() {
    fs::remove_all(scratch("x").parent_path());
  }

  void aTuneJustMadeLoadsItsBestSetAndTheDriveUsesIt() {
    // A real tune, small: the doorway, k_v searched below the default 0.5, three evaluations.
    const fs::path out = scratch("tune_doorway");
    fs::remove_all(out);
    const auto run = colav::test::runProgram(
        COLAV_SIM_EXE, "tune " + colav::test::shellQuoted((kScenarios / "doorway.yaml").string()) +
                           " --vary k_v=0.15:0.4 --budget 3 --objective time -q --out " +
                           colav::test::shellQuoted(out.string()),
        true);
    QVERIFY2(run.exit_code == 0, run.out.c_str());
    MainWindow w(nullptr, false);
    w.setRecording({});
    QVERIFY(w.open({kScenarios / "doorway.yaml", {}, {}}).ok());
    const colav::core::Params before = w.currentParams();
    auto best = colav::io::loadParams(out / "best.yaml", before);
    QVERIFY(best.ok());
    const double k_v = best.value().k_v;
    QVERIFY2(std::abs(k_v - before.k_v) > 1e-3,
             "the tune found the value the scenario has: no test");
    const colav::Status st = w.openTune(out);
    QVERIFY2(st.ok(), st ? "" : st.error().message.c_str());
    // The panel shows it (the box and the slider), and the drive runs with it.
    QCOMPARE(w.currentParams().k_v, k_v);
    QVERIFY(std::abs(shownValue(w, "k_v") - k_v) < 1e-3);
    QVERIFY(w.paramPanel()->sliderFor("k_v") != nullptr);
    const auto changed = w.paramPanel()->changedNames();
    QVERIFY(std::find(changed.begin(), changed.end(), "k_v") != changed.end());
    w.runFor(1.0);
    QVERIFY(w.latest() && w.latest()->has_cycle);
    QCOMPARE(w.latest()->params.k_v, k_v);
    // The Tune panel: every evaluation a point, the header of best.yaml.
    colav::gui::TuneView* view = w.tuneView();
    QCOMPARE(view->feasiblePoints() + view->infeasiblePoints(), 3);
    QVERIFY(view->headerText().startsWith("Found by colav-sim tune"));
    QVERIFY(view->headerText().contains("Tuned on 1 scenario(s): doorway.yaml"));
    QCOMPARE(view->yTitle(), QString("time [s]"));
    QVERIFY(view->summaryText().contains("lower is better"));
    QVERIFY(w.findChild<QDockWidget*>("tune")->isVisibleTo(&w));
  }

  void theBarnTunesPlotMarksTheInfeasibleAndFollowsTheBest() {
    MainWindow w(nullptr, false);
    w.setRecording({});
    QVERIFY(w.open({kScenarios / "doorway.yaml", {}, {}}).ok());
    QVERIFY(w.openTune(kBarnTune).ok());
    // What the file says, counted here line by line.
    int feasible = 0, infeasible = 0;
    std::vector<nlohmann::json> evals;
    for (const auto& l : lines(kBarnTune / "evaluations.jsonl")) {
      evals.push_back(nlohmann::json::parse(l));
      (evals.back()["feasible"].get<bool>() ? feasible : infeasible) += 1;
    }
    QVERIFY(infeasible > 0 && feasible > 0);
    colav::gui::TuneView* view = w.tuneView();
    QCOMPARE(view->feasiblePoints(), feasible);
    QCOMPARE(view->infeasiblePoints(), infeasible);
    // The best-so-far line ends at the objective of the evaluation the tune judged best, and
    // never goes down (a higher BARN score is better).
    const auto line = view->bestLine();
    QVERIFY(!line.empty());
    const int best = evals.back()["best_evaluation"].get<int>();
    QCOMPARE(line.back().second, evals.at(best - 1)["objective"].get<double>());
    QCOMPARE(line.back().first, static_cast<double>(evals.size()));
    for (size_t i = 1; i < line.size(); ++i) QVERIFY(line[i].second >= line[i - 1].second - 1e-12);
    const auto [lo, hi] = view->yRange();
    for (const auto& e : evals) {
      const double o = e["objective"].get<double>();
      QVERIFY(o >= lo && o <= hi);
    }
    QCOMPARE(view->yTitle(), QString("BARN score"));
    QVERIFY(view->summaryText().contains("higher is better"));
    QVERIFY(view->headerText().contains("Reached: mean score 0.4999"));
    QVERIFY(view->summaryText().contains("30 evaluations"));
    QCOMPARE(w.currentParams().k_v, 0.3012812529042934);
    QCOMPARE(w.currentParams().k_omega, 0.11640533897008709);
  }

  void aDamagedLineIsNamedAndNothingChanges() {
    MainWindow w(nullptr, false);
    w.setRecording({});
    QVERIFY(w.open({kScenarios / "doorway.yaml", {}, {}}).ok());
    QVERIFY(w.setParam("k_v", "0.42").ok());
    const fs::path dir = copyOfBarnTune("damaged");
    auto ls = lines(dir / "evaluations.jsonl");
    ls[6] = ls[6].substr(0, ls[6].size() / 2);  // line 7 cut short
    writeLines(dir / "evaluations.jsonl", ls);
    colav::Status st = w.openTune(dir);
    QVERIFY(!st.ok());
    QCOMPARE(QString::fromStdString(st.error().message),
             QString::fromStdString((dir / "evaluations.jsonl").string() +
                                    " line 7: not a line of JSON"));
    QCOMPARE(w.currentParams().k_v, 0.42);
    QVERIFY(!w.findChild<QDockWidget*>("tune")->isVisibleTo(&w));
    // A line of JSON that is no evaluation: what is wrong with it.
    ls = lines(kBarnTune / "evaluations.jsonl");
    auto j = nlohmann::json::parse(ls[2]);
    j["objective"] = "fast";
    ls[2] = j.dump();
    writeLines(dir / "evaluations.jsonl", ls);
    st = w.openTune(dir);
    QVERIFY(!st.ok());
    QVERIFY2(st.error().message ==
                 (dir / "evaluations.jsonl").string() + " line 3: \"objective\" is not a number",
             st.error().message.c_str());
    QCOMPARE(w.currentParams().k_v, 0.42);
    // best.yaml with a value out of its range: named by the parameter reader, nothing changes.
    writeLines(dir / "evaluations.jsonl", lines(kBarnTune / "evaluations.jsonl"));
    writeLines(dir / "best.yaml", {"# Found by hand", "k_v: banana"});
    st = w.openTune(dir);
    QVERIFY(!st.ok());
    QVERIFY2(st.error().message.find("best.yaml") != std::string::npos, st.error().message.c_str());
    QCOMPARE(w.currentParams().k_v, 0.42);
  }

  void aFolderThatIsNoTunesOutputIsRefused() {
    MainWindow w(nullptr, false);
    w.setRecording({});
    QVERIFY(w.open({kScenarios / "doorway.yaml", {}, {}}).ok());
    const fs::path empty = scratch("empty");
    fs::create_directories(empty);
    colav::Status st = w.openTune(empty);
    QVERIFY(!st.ok());
    QVERIFY2(st.error().message == empty.string() +
                                       ": no best.yaml; not the --out folder of colav-sim tune "
                                       "(best.yaml, evaluations.jsonl)",
             st.error().message.c_str());
    st = w.openTune(scratch("not_there"));
    QVERIFY(!st.ok());
    QVERIFY(st.error().message.find("no such folder") != std::string::npos);
    const fs::path only_best = scratch("only_best");
    fs::create_directories(only_best);
    fs::copy_file(kBarnTune / "best.yaml", only_best / "best.yaml",
                  fs::copy_options::overwrite_existing);
    st = w.openTune(only_best);
    QVERIFY(!st.ok());
    QVERIFY(st.error().message.find("no evaluations.jsonl") != std::string::npos);
    QCOMPARE(w.currentParams().k_v, w.paramPanel()->baseline().k_v);
  }

  void theStudiosCommandLineOpensATuneOrSaysWhy() {
    const std::string args =
        "--scenario " + colav::test::shellQuoted((kScenarios / "doorway.yaml").string()) +
        " --no-record --quit --report " + colav::test::shellQuoted(scratch("r.json").string());
    auto ok = colav::test::runProgram(
        COLAV_STUDIO_EXE, args + " --tune " + colav::test::shellQuoted(kBarnTune.string()), true);
    QVERIFY2(ok.exit_code == 0, ok.out.c_str());
    const fs::path dir = copyOfBarnTune("damaged_cli");
    auto ls = lines(dir / "evaluations.jsonl");
    ls[0] = "{";
    writeLines(dir / "evaluations.jsonl", ls);
    auto bad = colav::test::runProgram(
        COLAV_STUDIO_EXE, args + " --tune " + colav::test::shellQuoted(dir.string()), true);
    QCOMPARE(bad.exit_code, 2);
    QVERIFY2(bad.out.find((dir / "evaluations.jsonl").string() + " line 1: not a line of JSON") !=
                 std::string::npos,
             bad.out.c_str());
  }

  void theLiveViewToggleServesAndStops() {
    MainWindow w(nullptr, false);
    w.setRecording({});
    QVERIFY(w.open({kScenarios / "empty_room.yaml", {}, {}}).ok());
    colav::gui::LivePanel* panel = w.livePanel();
    QCOMPARE(panel->port(), colav::gui::LivePanel::kDefaultPort);
    QVERIFY(!w.liveAction()->isChecked());
    // Any free port, by the panel's own field and toggle.
    panel->setPort(0);
    w.liveAction()->trigger();
    QVERIFY(w.liveAction()->isChecked());
    const int port = w.livePort();
    QVERIFY(port > 0);
    QVERIFY(panel->statusText().contains(QString("ws://127.0.0.1:%1").arg(port)));
    QVERIFY(!panel->portBox()->isEnabled());
    // A second studio cannot take the same port: said, and its toggle stays off.
    MainWindow other(nullptr, false);
    other.setRecording({});
    QVERIFY(other.open({kScenarios / "empty_room.yaml", {}, {}}).ok());
    const colav::Status st = other.startLive(port);
    QVERIFY(!st.ok());
    QVERIFY2(st.error().message.find(std::to_string(port)) != std::string::npos,
             st.error().message.c_str());
    QVERIFY(!other.liveAction()->isChecked());
    QCOMPARE(other.livePort(), 0);
    QVERIFY(other.livePanel()->statusText().startsWith("Not serving: "));
    // A reset while serving keeps serving (the new drive goes to the same clients).
    w.resetDrive();
    QCOMPARE(w.livePort(), port);
    w.runFor(0.5);
    w.liveAction()->trigger();
    QVERIFY(!w.liveAction()->isChecked());
    QCOMPARE(w.livePort(), 0);
    QCOMPARE(panel->statusText(), QString("Not serving"));
    // The port is free again.
    QVERIFY(other.startLive(port).ok());
    other.stopLive();
  }
};

QTEST_MAIN(TuneLiveTest)
#include "tune_live_test.moc"
