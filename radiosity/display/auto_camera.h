// radiosity/display/auto_camera.h — where the display pass stands when neither --camera nor the
// scene says (#19: "place it inside the largest room, looking at its far wall").
#pragma once

#include "display/render.h"
#include "scene/scene.h"
#include "visibility/visibility.h"

namespace beamrad {

/// An interior scene's camera: inside its largest room, 1.6 m above the floor (or at 60 % of a
/// lower ceiling), near one end of the room's longer axis and looking along it at the far
/// wall, 60° field of view. The room is found by probing points on a grid over every floor
/// (FindFloors, workplane.h): a point is inside a room when the ray up meets a ceiling's front
/// and the four horizontal rays at eye height meet walls' fronts; the point whose four rays
/// span the largest area wins (the first in floor and grid order on a tie). No such point
/// (an exterior, an open model): AutomaticCamera(scene.Bounds()).
Camera AutomaticInteriorCamera(const Scene& scene, const SurfaceIntersector& rays);

}  // namespace beamrad
