#include "sim_controller.hpp"
#include "thread_handover.hpp"

#include "colav/sim/foxglove_server.hpp"
#include "colav/sim/replan.hpp"
#include "colav/sim/replay_robot.hpp"
#include "colav/sim/simulated_robot.hpp"

#include <chrono>
#include <cmath>
#include <algorithm>
#include <fstream>
#include <iterator>

namespace colav::gui {
namespace {

// While a drive plays, its report is made again at most this often (the views need it only
// once the drive ended; a paused drive's is made at once).
constexpr auto kReportEvery = std::chrono::seconds(1);
// As fast as possible still shows the drive: a snapshot at most this often.
constexpr auto kFastFrame = std::chrono::milliseconds(16);
// A link with no drive running is serviced this often (its heartbeats are at 1 Hz, the robot's
// scans at the laser's rate).
constexpr int kLinkServiceMs = 50;
// A drive whose robot went less than this far left nothing worth a recording.
constexpr double kMovedM = 0.01;

}  // namespace

void Trail::clear() {
  points_.clear();
  step_m_ = kStepM;
}

void Trail::add(const core::Vec2& p) {
  if (!points_.empty() && (p - points_.back()).norm() < step_m_) return;
  if (points_.size() >= kMaxPoints) {
    // Every other point, the first and the last kept: half the points, twice the spacing.
    const std::size_t n = points_.size();
    std::size_t kept = 0;
    for (std::size_t i = 0; i < n; i += 2) points_[kept++] = points_[i];
    if ((n - 1) % 2 != 0) points_[kept++] = points_[n - 1];
    points_.resize(kept);
    step_m_ *= 2.0;
  }
  points_.push_back(p);
}

SimController::SimController(QObject* parent) : QObject(parent), timer_(this), link_timer_(this) {
  qRegisterMetaType<SnapshotPtr>();
  qRegisterMetaType<sim::Scenario>();
  qRegisterMetaType<core::Params>();
  qRegisterMetaType<sim::GoalSpec>();
  qRegisterMetaType<RobotAddress>();
  qRegisterMetaType<LinkRobotPtr>();
  qRegisterMetaType<RecordingPtr>();
  qRegisterMetaType<HandedLinkRobot>();
  connect(&timer_, &QTimer::timeout, this, &SimController::tick);
  connect(&link_timer_, &QTimer::timeout, this, &SimController::serviceLink);
}

void SimController::serviceLink() {
  if (link_ && !playing_) link_->service();
  adoptRobotLatch();
}

void SimController::adoptRobotLatch() {
  if (!link_ || !session_ || emergency_) return;
  // A release just sent is not contradicted by the robot's status from before it.
  constexpr auto kReleaseGrace = std::chrono::milliseconds(1500);
  if (std::chrono::steady_clock::now() - released_at_ < kReleaseGrace) return;
  if (!link_->status().emergency_latched) return;
  // The robot holds an emergency stop (from before a reconnection, its own button, another
  // operator): the drive shows it, holds its clocks, and the release frees the robot.
  emergency_ = true;
  session_->setEmergencyStop(true);
  publish();
}

SimController::~SimController() {
  finishRecording();
  live_.reset();
}

void SimController::setRecording(const std::filesystem::path& folder, std::uintmax_t cap_bytes) {
  record_folder_ = folder;
  record_cap_ = cap_bytes;
}

void SimController::closeRecordingInto(const std::filesystem::path& file) {
  std::error_code ec;
  if (recorder_ && !recording_file_.empty() &&
      std::filesystem::equivalent(file, recording_file_, ec)) {
    finishRecording();
  }
}

void SimController::finishRecording() {
  if (!recorder_) return;
  const sim::RunReport report = session_ ? session_->report() : sim::RunReport{};
  if (Status st = recorder_->close(session_ ? &report : nullptr); !st) {
    handover::release(this);
    emit problem(QString::fromStdString(st.error().message));
  }
  recorder_.reset();
  // A drive that never moved (a reset, an opening, a connection) leaves no file behind.
  if (report.path_length_m < kMovedM && !recording_file_.empty()) {
    std::error_code ec;
    std::filesystem::remove(recording_file_, ec);
    recording_file_.clear();
  }
}

void SimController::load(const sim::Scenario& scenario, const core::Params& params) {
  if (replay_) {
    replay_.reset();
    backend_factory_ = {};
  }
  scenario_ = scenario;
  params_ = params;
  goal_override_.reset();
  reset();
}

void SimController::setBackendFactory(BackendFactory factory) {
  backend_factory_ = std::move(factory);
}

void SimController::reset() {
  restart();
  publish();
}

void SimController::dropLink() {
  finishRecording();
  finishLiveDrive();
  session_.reset();  // the drive lets go of the robot first
  link_timer_.stop();
  link_.reset();     // then the link: the robot is told to stand and released
}

void SimController::restart() {
  halt();
  std::unique_ptr<sim::RobotBackend> backend;
  replay_robot_ = nullptr;  // a replay's factory sets it anew
  if (backend_factory_) backend = backend_factory_(scenario_);
  finishRecording();
  finishLiveDrive();
  session_.reset();
  sim::Scenario scenario = scenario_;
  core::Params params = params_;
  // The lower of the scenario's limits and the robot's hold.
  if (link_) sim::holdLowerLimits(link_->robotLimits(), scenario.robot, params);
  if (!backend) backend = std::make_unique<sim::SimulatedRobot>(scenario);
  sim::RunHooks hooks;
  recording_file_.clear();
  if (!record_folder_.empty() && !replay_) {  // a replay is a recording already
    std::error_code ec;
    std::filesystem::create_directories(record_folder_, ec);
    const std::filesystem::path file = sim::newRecordingPath(record_folder_, scenario.name);
    std::ifstream text_in(scenario.file);
    const std::string text((std::istreambuf_iterator<char>(text_in)),
                           std::istreambuf_iterator<char>());
    auto rec = sim::Recorder::create(file, scenario.name, text, std::string(backend->name()));
    if (rec) {
      recorder_ = std::move(rec.value());
      recording_file_ = file;
      sim::enforceRecordingCap(record_folder_, record_cap_, file);
    } else {
      handover::release(this);
      emit problem(QString::fromStdString(rec.error().message + " (this drive is not recorded)"));
    }
  }
  // The file's recorder and the live view's, whichever there are.
  hooks.on_command = [this](const sim::CycleRecord& c) {
    if (recorder_) recorder_->cycle(c);
    if (live_recorder_) live_recorder_->cycle(c);
  };
  session_ = std::make_unique<sim::DriveSession>(scenario, std::move(backend), params, hooks);
  if (live_) startLiveDrive();
  if (goal_override_) session_->setGoal(*goal_override_);
  session_->setMode(mode_);
  if (emergency_) session_->setEmergencyStop(true);  // a new drive does not release it
  trail_.clear();
  if (const sim::GroundTruth* truth = session_->groundTruth(); truth != nullptr && truth->truth()) {
    trail_.add(session_->pose().position());
  }
  history_.clear();
  report_at_ = {};
}

void SimController::play() {
  if (session_ && session_->ended() &&
      (mode_ != sim::DriveMode::kAutonomous ||
       session_->report().outcome != sim::RunOutcome::kReached)) {
    // Play after a stuck or timed-out drive (new parameters, say), or to teleoperate after the
    // end, goes on from where the robot stands, as a new goal would.
    if (session_->driveOn(session_->scenario().goal)) preview_.reset();
  }
  if (!session_ || session_->ended()) {
    if (session_) {
      handover::release(this);
      emit problem(tr("The drive has ended (%1): set a new goal to drive on, or reset (Ctrl+R)")
                       .arg(QString::fromUtf8(sim::toString(session_->report().outcome).data())));
    }
    handover::release(this);
    emit playingChanged(false);  // the button follows what the drive does
    return;
  }
  if (!playing_) session_->resume();
  preview_.reset();
  playing_ = true;
  const double period_s = 1.0 / scenario_.laser.rate_hz;
  // A real robot sets the pace itself: each cycle waits for its next scan.
  const bool real_time = session_->backend().traits().real_time;
  timer_.start(speed_ > 0 && !real_time ? static_cast<int>(std::lround(1000.0 * period_s / speed_))
                                         : 0);
  handover::release(this);
  emit playingChanged(true);
}

void SimController::pause() {
  const bool was_playing = playing_;
  halt();
  if (was_playing) publish();  // the views say paused
}

void SimController::halt() {
  timer_.stop();
  if (playing_) {
    playing_ = false;
    // A paused robot stands; the link goes on being serviced.
    if (link_) link_->stop();
    handover::release(this);
    emit playingChanged(false);
  }
}

void SimController::step() {
  halt();
  if (session_) session_->resume();
  cycleOnce();
  publish();
}

void SimController::setSpeed(double factor) {
  speed_ = factor;
  if (playing_) play();  // restart the timer at the new period
}

void SimController::setParams(const core::Params& params) {
  if (!session_) return;
  if (Status st = session_->setParams(params); !st) {
    handover::release(this);
    emit problem(QString::fromStdString(st.error().message));
    return;
  }
  params_ = params;
  if (replay_) updateMarks();  // where these parameters would change the recorded commands most
  if (!playing_) {
    // Shown at once: the current frame planned again with them.
    preview_ = session_->previewPlan(params);
    publish();
  }
}

void SimController::setGoal(const sim::GoalSpec& goal) {
  goal_override_ = goal;
  if (session_ && session_->ended()) {
    // As rviz's goal tool: a goal after the end drives on from where the robot stands.
    if (Status st = session_->driveOn(goal); !st) {
      handover::release(this);
      emit problem(QString::fromStdString(st.error().message));
    } else {
      preview_.reset();
      play();
    }
  } else if (session_) {
    session_->setGoal(goal);
    if (!playing_) preview_ = session_->previewPlan(session_->planner().params());
  }
  publish();
}

void SimController::setMode(sim::DriveMode mode) {
  mode_ = mode;
  if (session_) session_->setMode(mode);
  publish();
}

void SimController::setTeleop(const sim::TeleopInput& input) {
  if (!session_) return;
  session_->setTeleop(input);
  if (!input.deadman) publish();  // show the stop at once
}

namespace {

/// The studio's robot as the drive's backend: the drive owns this, the studio shares the robot
/// (for its status line and an emergency stop that does not wait for a cycle).
class SharedLinkRobot final : public sim::RobotBackend {
 public:
  explicit SharedLinkRobot(LinkRobotPtr robot) : r_(std::move(robot)) {}
  [[nodiscard]] std::string_view name() const override { return r_->name(); }
  bool nextFrame(sim::SensorFrame& frame) override { return r_->nextFrame(frame); }
  void sendCommand(const core::Command& c) override { r_->sendCommand(c); }
  void stop() override { r_->stop(); }
  void emergencyStop() override { r_->emergencyStop(); }
  void releaseEmergency() override { r_->releaseEmergency(); }
  [[nodiscard]] core::Command command() const override { return r_->command(); }
  [[nodiscard]] sim::BackendTraits traits() const override { return r_->traits(); }
  [[nodiscard]] sim::GroundTruth* groundTruth() override { return r_->groundTruth(); }
  [[nodiscard]] double reactionAllowance() const override { return r_->reactionAllowance(); }
  [[nodiscard]] std::string error() const override { return r_->error(); }

 private:
  LinkRobotPtr r_;
};

}  // namespace

void SimController::connectRobot(const RobotAddress& address) {
  halt();
  auto robot = sim::LinkRobot::connectUdp(address.host, address.port, address.robot_id,
                                          address.key_file);
  if (!robot) {
    handover::release(this);
    emit robotConnected({nullptr, this}, QString::fromStdString(robot.error().message));
    return;
  }
  link_ = LinkRobotPtr(std::move(robot.value()));
  link_timer_.start(kLinkServiceMs);
  link_->stop();  // stands, and the commands it repeats measure the round trip while paused
  replay_.reset();
  backend_factory_ = [link = link_](const sim::Scenario&) {
    return std::make_unique<SharedLinkRobot>(link);
  };
  reset();
  handover::release(this);
  emit robotConnected({link_, this}, QString::fromStdString(std::string(link_->name())));
}

void SimController::openRecording(const RecordingPtr& recording, const std::string& name,
                                  const core::Params& params) {
  halt();
  if (link_) {
    dropLink();
    handover::release(this);
    emit robotConnected({nullptr, this}, tr("simulator"));
  }
  replay_ = recording;
  scenario_ = sim::replayScenario(*recording);
  params_ = params;
  goal_override_.reset();
  mode_ = sim::DriveMode::kAutonomous;
  backend_factory_ = [this, recording, name](const sim::Scenario&) {
    auto robot = std::make_unique<sim::ReplayRobot>(recording, "replay " + name);
    replay_robot_ = robot.get();  // the drive owns it from now on
    return robot;
  };
  updateMarks();
  restart();
  cycleOnce();  // the first recorded cycle, shown
  publish();
}

void SimController::updateMarks() {
  replay_marks_.clear();
  if (!replay_) return;
  replay_marks_ = sim::replan(*replay_, params_).summary.changed_most;
}

void SimController::seek(int index) {
  if (!replay_) return;
  restart();
  const int n = static_cast<int>(replay_->cycles.size());
  const int to = std::clamp(index, 0, std::max(0, n - 1));
  for (int i = 0; i <= to && !session_->ended(); ++i) cycleOnce();
  publish();
}

void SimController::disconnectRobot() {
  halt();
  backend_factory_ = {};
  dropLink();
  reset();
  handover::release(this);
  emit robotConnected({nullptr, this}, tr("simulator"));
}

void SimController::setEmergencyStop(bool latched) {
  emergency_ = latched;
  if (session_) session_->setEmergencyStop(latched);
  if (!latched && link_) {
    link_->releaseEmergency();  // whoever latched it: the drive may not have known
    released_at_ = std::chrono::steady_clock::now();
  }
  publish();
}

void SimController::startLiveDrive() {
  live_recorder_.reset();
  if (!session_) return;
  const sim::Scenario& scenario = session_->scenario();
  std::ifstream text_in(scenario.file);
  const std::string text((std::istreambuf_iterator<char>(text_in)),
                         std::istreambuf_iterator<char>());
  auto rec = sim::Recorder::create(
      {}, scenario.name, text, std::string(session_->backend().name()),
      [this](std::uint16_t channel, std::uint64_t t, const std::string& data) {
        if (live_) {
          live_->publish(channel, t, data);
        } else if (live_starting_) {
          live_early_.push_back({channel, t, data});
        }
      });
  if (!rec) {
    handover::release(this);
    emit problem(QString::fromStdString(rec.error().message + " (the live view shows no drive)"));
    return;
  }
  live_recorder_ = std::move(rec.value());
}

void SimController::finishLiveDrive() {
  if (!live_recorder_) return;
  // The report ends the drive for the clients too.
  const sim::RunReport report = session_ ? session_->report() : sim::RunReport{};
  (void)live_recorder_->close(session_ ? &report : nullptr);  // no file: nothing to fail
  live_recorder_.reset();
}

void SimController::startLive(int port) {
  stopLive();
  if (port < 0 || port > 65535) {
    handover::release(this);
    emit liveChanged(false, 0, tr("the live view's port %1 is not 0 to 65535").arg(port));
    return;
  }
  // The channels are a recording's; the drive's messages until the server listens wait.
  live_starting_ = true;
  live_early_.clear();
  startLiveDrive();
  std::vector<sim::LiveChannel> channels;
  if (live_recorder_) {
    for (const sim::RecordedChannel& c : live_recorder_->channels()) {
      channels.push_back({c.id, c.topic, c.schema_name, c.schema});
    }
  }
  // The wall clock at the drive's time 0 (serverInfo's stamp_zero_unix_ns), as run tells it.
  const double drive_now_s = session_ ? session_->now() : 0.0;
  const auto unix_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(
          std::chrono::system_clock::now().time_since_epoch())
          .count() -
      static_cast<long long>(std::llround(1e9 * (std::isfinite(drive_now_s) ? drive_now_s : 0.0)));
  auto server = sim::FoxgloveServer::start(
      "127.0.0.1", static_cast<std::uint16_t>(port), std::move(channels),
      "colav-studio " + scenario_.name, static_cast<std::uint64_t>(std::max<long long>(0, unix_ns)),
      [this](const std::string& topic, const std::string&, const std::string& json) {
        live_teleop_.take(topic, json);  // the server's thread: the teleop hands it over
      });
  live_starting_ = false;
  if (!server) {
    live_early_.clear();
    live_recorder_.reset();
    handover::release(this);
    emit liveChanged(false, 0, QString::fromStdString(server.error().message));
    return;
  }
  live_ = std::move(server.value());
  for (const EarlyMessage& m : live_early_) live_->publish(m.channel, m.t, m.data);
  live_early_.clear();
  handover::release(this);
  emit liveChanged(true, live_->port(), {});
}

void SimController::stopLive() {
  if (!live_) return;
  finishLiveDrive();
  live_.reset();  // the clients told the drive ended
  if (live_driving_ && session_) session_->setTeleop({});  // a client gone drives no more
  live_driving_ = false;
  handover::release(this);
  emit liveChanged(false, 0, {});
}

void SimController::applyLiveTeleop() {
  if (!live_ || !session_) return;
  const auto input = live_teleop_.poll(session_->planner().params());
  // Only the simulator takes Twists, as in colav-sim run: an unauthenticated port must not
  // drive a real robot (a UDP robot) or rewrite a replay.
  // The scenario's simulator is the robot exactly when no backend factory makes another.
  if (!input || backend_factory_) return;
  if (mode_ != sim::DriveMode::kDirect) {
    mode_ = sim::DriveMode::kDirect;
    session_->setMode(mode_);
    handover::release(this);
    emit modeTaken(mode_);
  }
  session_->setTeleop(*input);  // capped by Planner::limit, as every teleop command
  live_driving_ = input->deadman;
}

void SimController::runFor(double seconds) {
  halt();
  if (!session_) return;
  session_->resume();
  const double until = session_->now() + seconds - 1e-9;
  while (!session_->ended() && session_->now() < until) cycleOnce();
  publish();
}

void SimController::tick() {
  if (!session_) return;
  if (speed_ > 0 || session_->backend().traits().real_time) {
    cycleOnce();
  } else {
    const auto start = std::chrono::steady_clock::now();
    while (!session_->ended() && std::chrono::steady_clock::now() - start < kFastFrame) cycleOnce();
  }
  if (session_->ended()) {
    halt();
    // The drive is over: the robot stands and another operator may take it; the link lives on.
    if (link_) link_->releaseControl();
  }
  publish();
}

void SimController::cycleOnce() {
  if (!session_) return;
  preview_.reset();
  adoptRobotLatch();
  applyLiveTeleop();
  if (!session_->cycle()) return;
  const sim::SimState st = state();
  Sample sample;
  sample.t_s = st.t_s;
  sample.command = st.command;
  sample.velocity = st.velocity;
  sample.clearance_m = st.clearance_m;
  if (const core::StepResult* r = session_->lastResult()) sample.times = r->diagnostics.times;
  if (const sim::ReplayRobot* replay = replayRobot(); replay != nullptr && replay->current()) {
    sample.recorded_command = replay->current()->planner_command;
  }
  history_.push_back(sample);
  while (!history_.empty() && history_.front().t_s < st.t_s - kHistoryS) history_.pop_front();
  trail_.add(st.pose.position());
}

const sim::ReplayRobot* SimController::replayRobot() const {
  if (!replay_ || !session_) return nullptr;
  return replay_robot_;
}

sim::SimState SimController::state() const {
  const sim::RobotBackend& backend = session_->backend();
  const sim::GroundTruth* ground_truth = session_->groundTruth();
  if (auto truth = ground_truth != nullptr ? ground_truth->truth() : std::nullopt) {
    truth->command = backend.command();  // the set-point in force now, not at the last step
    return *truth;
  }
  // No ground truth: what the robot last reported, the clearance its laser sensed.
  const sim::SensorFrame& f = session_->lastFrame();
  sim::SimState st;
  st.t_s = session_->now();
  st.pose = f.pose;
  st.velocity = f.velocity;
  st.command = backend.command();
  st.clearance_m = session_->sensedClearance();
  return st;
}

void SimController::publish() {
  if (!session_) return;
  auto s = std::make_shared<Snapshot>();
  const sim::SimState st = state();
  s->t_s = st.t_s;
  s->pose = st.pose;
  s->velocity = st.velocity;
  s->clearance_m = st.clearance_m;
  s->command = st.command;  // the set-point in force now (a stop shows at once)
  s->footprint = scenario_.robot.footprint();  // the one outline: a round robot is its circle
  if (const sim::GroundTruth* truth = session_->groundTruth(); truth != nullptr && truth->world()) {
    s->shapes = truth->world()->presentShapes();
  }
  s->backend = std::string(session_->backend().name());
  s->emergency = session_->emergencyStopped();
  s->recording = recording_file_.string();
  if (replay_) {
    const sim::ReplayRobot* replay = replayRobot();
    const sim::RecordedCycle* c = replay != nullptr ? replay->current() : nullptr;
    RecordedView v;
    v.cycles = static_cast<int>(replay_->cycles.size());
    v.marks = replay_marks_;
    if (c != nullptr) {
      v.raw_path = c->raw_path;
      v.smoothed_path = c->smoothed_path;
      v.has_triangle = c->has_triangle;
      v.triangle = c->triangle;
      v.command = c->planner_command;
      v.outcome = c->outcome;
      v.index = replay->index();
    }
    s->recorded = std::move(v);
  }
  s->trail = trail_.points();
  s->history.assign(history_.begin(), history_.end());
  s->goal = session_->scenario().goal;
  const auto now = std::chrono::steady_clock::now();
  if (!playing_ || session_->ended() || now - report_at_ >= kReportEvery) {
    report_ = session_->report();
    report_at_ = now;
  }
  s->report = report_;
  s->ended = session_->ended();
  s->playing = playing_;
  s->scenario_name = scenario_.name;
  s->params = session_->planner().params();
  s->mode = session_->mode();
  const core::StepResult* r = preview_ ? &*preview_ : session_->lastResult();
  s->preview = preview_.has_value();
  if (preview_) s->params = params_;
  if (r != nullptr) {
    s->has_cycle = true;
    s->outcome = r->outcome;
    s->planner_command = r->command;
    s->message = r->message;
    s->diagnostics = r->diagnostics;
    const sim::SensorFrame& f = session_->lastFrame();
    s->hits = f.scan.hitPoints(f.pose);
  }
  handover::release(this);
  emit snapshotReady(std::move(s));
}

}  // namespace colav::gui
