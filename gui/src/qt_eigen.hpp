#pragma once

// The one place where Qt and Eigen meet.
#include <QPointF>

#include "colav/core/types.hpp"

namespace colav::gui {

inline QPointF toQt(const core::Vec2& v) { return {v.x(), v.y()}; }
inline core::Vec2 toEigen(const QPointF& p) { return {p.x(), p.y()}; }

}  // namespace colav::gui
