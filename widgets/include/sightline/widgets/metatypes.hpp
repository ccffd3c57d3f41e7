#pragma once
// Core value types carried by Qt signals (queued connections and QSignalSpy need them).
#include <QMetaType>

#include "sightline/common/params.hpp"
#include "sightline/common/types.hpp"
#include "sightline/control/arbiter.hpp"

Q_DECLARE_METATYPE(sightline::ParamValues)
Q_DECLARE_METATYPE(sightline::Twist)
Q_DECLARE_METATYPE(sightline::DriveMode)
