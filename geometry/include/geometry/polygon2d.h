#pragma once
// Plane polygons: area, containment, distances, convex clipping. Polygons are vertex loops;
// "convex" ones are counter-clockwise.

#include <Eigen/Core>
#include <vector>

namespace cellplan::geometry {

using Polygon2d = std::vector<Eigen::Vector2d>;

double signedArea(const Polygon2d& polygon);                        // > 0 counter-clockwise
bool contains(const Polygon2d& polygon, const Eigen::Vector2d& p);  // even-odd rule, any simple polygon
double distanceToBoundary(const Polygon2d& polygon, const Eigen::Vector2d& p);
// The part of `subject` inside the convex, counter-clockwise `clip` (Sutherland-Hodgman).
Polygon2d clipConvex(const Polygon2d& subject, const Polygon2d& clip);
// True when the convex `inner` lies within the simple `outer`, at least `margin` from its edges.
bool containsConvex(const Polygon2d& outer, const Polygon2d& inner, double margin);

// A counter-clockwise polygon with its edges pushed outward by d (inward for d < 0), mitred, the
// miter capped at 2|d| so sharp corners do not spike.
Polygon2d offsetPolygon(const Polygon2d& polygon, double d);

}  // namespace cellplan::geometry
