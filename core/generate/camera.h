// A pinhole camera for the procedural generators: the view direction through a pixel.
#pragma once

#include <cmath>
#include <numbers>

namespace hdrcast {

struct PinholeCamera {
  double yaw_deg = 0, pitch_deg = 0, fov_deg = 70;

  // Unit direction (y up) through the centre of pixel (x, y) of a width x height image.
  void direction(int x, int y, int width, int height, double d[3]) const {
    const double pi = std::numbers::pi;
    const double t = std::tan(fov_deg * pi / 360);
    const double u = ((x + 0.5) / width * 2 - 1) * t * width / height;
    const double v = (1 - (y + 0.5) / height * 2) * t;
    const double cy = std::cos(yaw_deg * pi / 180), sy = std::sin(yaw_deg * pi / 180);
    const double cp = std::cos(pitch_deg * pi / 180), sp = std::sin(pitch_deg * pi / 180);
    // Camera looks along +x at yaw 0; pitch tilts up.
    const double fx = cp * cy, fy = sp, fz = cp * sy;    // forward
    const double rx = -sy, rz = cy;                      // right (horizontal)
    const double ux = -sp * cy, uy = cp, uz = -sp * sy;  // up
    double dx = fx + u * rx + v * ux, dy = fy + v * uy, dz = fz + u * rz + v * uz;
    const double n = std::sqrt(dx * dx + dy * dy + dz * dz);
    d[0] = dx / n;
    d[1] = dy / n;
    d[2] = dz / n;
  }
};

}  // namespace hdrcast
