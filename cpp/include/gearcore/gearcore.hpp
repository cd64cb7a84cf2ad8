// The whole public C++ API of gearcore's core (CMake target gearcore::core) in one include.
//
// Everything under include/gearcore/ is the public surface: the model builder and its
// element laws, simulate() and the Solution it returns, batch runs, the linearization at
// rest, the solution queries (sample windows, rattle criteria) and the signal statistics.
// The C API is a separate library (gearcore::c) with its own header, gearcore_c.h.
// CMakeLists.txt checks that this file names every public header and that each of them
// compiles on its own.
#pragma once

#include "gearcore/batch.hpp"
#include "gearcore/element.hpp"
#include "gearcore/elements/clearance.hpp"
#include "gearcore/elements/clutch_damper.hpp"
#include "gearcore/elements/drag.hpp"
#include "gearcore/elements/gear_mesh.hpp"
#include "gearcore/elements/rack_mesh.hpp"
#include "gearcore/elements/spring_damper.hpp"
#include "gearcore/linearization.hpp"
#include "gearcore/model.hpp"
#include "gearcore/moments.hpp"
#include "gearcore/motion.hpp"
#include "gearcore/rattle.hpp"
#include "gearcore/simulate.hpp"
#include "gearcore/solution.hpp"
#include "gearcore/stick_slip.hpp"
#include "gearcore/window.hpp"
