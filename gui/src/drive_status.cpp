#include "drive_status.hpp"

#include <QCoreApplication>

#include <filesystem>

namespace colav::gui {
namespace {

QString tr(const char* text) { return QCoreApplication::translate("DriveStatus", text); }
QString utf8(std::string_view s) { return QString::fromUtf8(s.data(), static_cast<int>(s.size())); }

}  // namespace

DriveStatus driveStatus(const Snapshot& s, bool deadman) {
  DriveStatus st;
  if (s.ended) {
    st.state = DriveState::kEnded;
    st.headline = tr("ended: %1").arg(utf8(sim::toString(s.report.outcome)));
    if (!s.report.message.empty()) {
      st.headline += QStringLiteral(" \u2014 ") + QString::fromStdString(s.report.message);
    }
    const bool good = s.report.outcome == sim::RunOutcome::kReached && !s.report.collided;
    st.color = good ? QColor(0x1b, 0x7a, 0x2e) : QColor(0xb0, 0x00, 0x00);
    return st;
  }
  if (s.emergency) {
    st.state = DriveState::kEmergency;
    st.headline = tr("EMERGENCY STOP latched");
    st.color = QColor(0xc6, 0x28, 0x28);
    return st;
  }
  if (!s.playing) {
    st.state = DriveState::kPaused;
    st.headline = s.preview ? tr("paused (this frame re-planned with the new parameters)")
                            : tr("paused");
    st.color = QColor(0x55, 0x55, 0x55);
    return st;
  }
  if (s.mode != sim::DriveMode::kAutonomous) {
    st.state = DriveState::kTeleop;
    st.headline = tr("teleop (%1): %2")
                      .arg(utf8(sim::toString(s.mode)),
                           deadman ? tr("driving") : tr("hold a drive key or the stick to move"));
    st.color = QColor(0x0d, 0x47, 0xa1);
    return st;
  }
  st.state = DriveState::kDriving;
  st.headline = tr("driving");
  st.color = QColor(0x1b, 0x5e, 0x20);
  return st;
}

QString statusLine(const Snapshot& s, const DriveStatus& status) {
  QString line = status.headline + tr("   t = %1 s   v = %2 m/s   x = %3 m, y = %4 m   %5 (%6)")
                                       .arg(s.t_s, 0, 'f', 1)
                                       .arg(s.velocity.v, 0, 'f', 2)
                                       .arg(s.pose.x, 0, 'f', 2)
                                       .arg(s.pose.y, 0, 'f', 2)
                                       .arg(QString::fromStdString(s.scenario_name),
                                            QString::fromStdString(s.backend));
  if (s.has_cycle && !s.ended) {
    line += tr("   planner: %1").arg(utf8(core::toString(s.outcome)));
    if (!s.message.empty()) line += QStringLiteral(", ") + QString::fromStdString(s.message);
  }
  if (!s.recording.empty()) {
    line +=
        tr("   recording: %1")
            .arg(QString::fromStdString(std::filesystem::path(s.recording).filename().string()));
  }
  return line;
}

}  // namespace colav::gui
