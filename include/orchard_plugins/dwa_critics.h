// The DWA's score terms (paper eq. 8 and its improvements), one class a file under critics/:
// the interface and what the critics read (trajectory_critic.h), then heading, velocity, path
// distance, path alignment and clearance (eq. 9, the terminal check). This header includes them
// all, for code that uses the set as a whole.
#pragma once

#include "orchard_plugins/critics/clearance_critic.h"
#include "orchard_plugins/critics/heading_critic.h"
#include "orchard_plugins/critics/path_alignment_critic.h"
#include "orchard_plugins/critics/path_distance_critic.h"
#include "orchard_plugins/critics/trajectory_critic.h"
#include "orchard_plugins/critics/velocity_critic.h"
