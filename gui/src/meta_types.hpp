#pragma once

// The value types that cross threads in queued signals; declared before any signal uses them.
#include <QMetaType>

#include "colav/core/params.hpp"
#include "colav/sim/scenario.hpp"
#include "snapshot.hpp"

Q_DECLARE_METATYPE(colav::gui::SnapshotPtr)
Q_DECLARE_METATYPE(colav::sim::Scenario)
Q_DECLARE_METATYPE(colav::core::Params)
Q_DECLARE_METATYPE(colav::sim::GoalSpec)
