#include "sim_bridge/scene_mjcf.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include "sim_bridge/internal/mjcf_text.h"
#include "sim_bridge/internal/seeded_random.h"
#include "sim_bridge/robot_mjcf.h"

namespace burrow::sim {
namespace {

using internal::MjcfNumber;

constexpr double kPi = 3.14159265358979323846;
// m each stave reaches past its polygon corner (GeneratePipe); more than the ~3 cm a foot sinks.
constexpr double kStaveOverlap = 0.05;
// The entrance's bed (kPipeBedGeom): its top this far under the inner bottom (deeper than a foot
// sinks into the floor staves, so a foot on the floor never touches it), this long into the pipe.
constexpr double kPipeBedBelowFloor = 0.04;
constexpr double kPipeBedLength = 0.5;
// Contact parameters every world geom carries: the menagerie foot's soft contact (see the header).
constexpr const char* kWorldContact = "priority=\"2\" condim=\"6\" solimp=\"0.015 1 0.031\"";

std::string Friction(double sliding) { return "friction=\"" + MjcfNumber(sliding) + " 0.02 0.01\""; }

// Quaternion (w x y z) of a rotation by `angle` about world x.
std::string QuatAboutX(double angle) {
  return "quat=\"" + MjcfNumber(std::cos(angle / 2)) + " " + MjcfNumber(std::sin(angle / 2)) + " 0 0\"";
}

void EmitFlat(const FlatOptions& flat, std::ostringstream& out) {
  out << "<geom name=\"" << kFloorGeom << "\" type=\"plane\" size=\"0 0 0.05\" group=\"" << kGroupWorldVisible
      << "\" contype=\"0\" conaffinity=\"" << kContactDefault << "\" " << kWorldContact << " "
      << Friction(flat.friction) << "/>\n";
}

// Quaternion (w x y z) of a rotation by `roll` about world x, then by `pitch` about the rotated y.
std::string QuatRollPitch(double roll, double pitch) {
  const double cx = std::cos(roll / 2), sx = std::sin(roll / 2);
  const double cy = std::cos(pitch / 2), sy = std::sin(pitch / 2);
  return "quat=\"" + MjcfNumber(cx * cy) + " " + MjcfNumber(sx * cy) + " " + MjcfNumber(cx * sy) + " " +
         MjcfNumber(sx * sy) + "\"";
}

// A straight run of the walls' centre line: the entry straight, a chord of the bend (between two
// points of its arc), or the exit straight. The walls are straight pipe along each run, mitred
// where two meet.
struct Run {
  double s0, s1;         // m along the centre line
  CentrelinePose start;  // its first point; `heading` is the run's direction
  double length;         // m of run (s1 - s0 on the straights, the chord in the bend)
  bool chord;
  // m along the run of the point s along the centre line (proportional along a chord).
  double Along(double s) const { return chord ? (s - s0) * length / (s1 - s0) : s - s0; }
};

// The entry straight, the bend's chords and the exit straight (one run without a bend).
std::vector<Run> RunsOf(const PipeOptions& pipe, const PipeLayout& layout) {
  const PipeCentreline& line = layout.centreline;
  if (!line.has_bend()) return {{0.0, pipe.length, line.PoseAt(0.0), pipe.length, false}};
  std::vector<Run> runs = {{0.0, line.bend_start(), line.PoseAt(0.0), line.bend_start(), false}};
  const double step = (line.bend_end() - line.bend_start()) / layout.bend_segments;
  for (int j = 0; j < layout.bend_segments; ++j) {
    const double s0 = line.bend_start() + j * step;
    const double s1 = j + 1 == layout.bend_segments ? line.bend_end() : s0 + step;
    const CentrelinePose a = line.PoseAt(s0), b = line.PoseAt(s1);
    runs.push_back(
        {s0, s1, {a.x, a.y, std::atan2(b.y - a.y, b.x - a.x)}, std::hypot(b.x - a.x, b.y - a.y), true});
  }
  runs.push_back(
      {line.bend_end(), pipe.length, line.PoseAt(line.bend_end()), pipe.length - line.bend_end(), false});
  return runs;
}

// A length of pipe wall between two cuts, s along the pipe from its entrance, on one run: its inner
// radius runs linearly from r0 to r1, and its boxes reach ext0 / ext1 past butt cuts into the
// neighbours' wall. Where two runs meet at a mitre the turn (rad, positive to the left) is turn0 /
// turn1 instead, and each stave's reach is its own (MitreReach).
struct Piece {
  double s0, s1;
  double r0, r1;
  std::size_t run = 0;
  double ext0 = 0.0, ext1 = 0.0;
  double turn0 = 0.0, turn1 = 0.0;
  bool straight() const { return r0 == r1; }
};

// The wall between consecutive `cuts` (0 to the pipe's length; the runs' ends among them). Like the
// staves around the circumference, a piece reaches kStaveOverlap past a cut where the wall runs
// straight on or turns toward the axis (the extension then lies in the neighbour's wall), but not
// where it turns away (it would stand in the pipe): a foot sunk at the seam of two butted boxes is
// pushed out sideways.
std::vector<Piece> PiecesBetween(std::vector<double> cuts, const PipeOptions& pipe, const PipeLayout& layout,
                                 const std::vector<Run>& runs) {
  for (const Run& run : runs) cuts.push_back(run.s0);
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  const double taper =
      layout.has_reducer() ? (layout.exit_radius - layout.radius) / pipe.reducer.length_m : 0.0;
  std::vector<Piece> pieces;
  std::vector<double> slopes;
  std::size_t run = 0;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    const double mid = layout.x_start + (cuts[i] + cuts[i + 1]) / 2;
    while (run + 1 < runs.size() && cuts[i] >= runs[run + 1].s0) ++run;
    pieces.push_back({cuts[i], cuts[i + 1], layout.RadiusAt(layout.x_start + cuts[i]),
                      layout.RadiusAt(layout.x_start + cuts[i + 1]), run});
    slopes.push_back(mid > layout.reducer_start_x && mid < layout.reducer_end_x ? taper : 0.0);
  }
  for (std::size_t i = 0; i + 1 < pieces.size(); ++i) {
    Piece& piece = pieces[i];
    Piece& next = pieces[i + 1];
    if (next.run != piece.run) {
      piece.turn1 = next.turn0 =
          std::remainder(runs[next.run].start.heading - runs[piece.run].start.heading, 2 * kPi);
    } else if (slopes[i + 1] <= slopes[i]) {
      piece.ext1 = next.ext0 = kStaveOverlap;
    }
  }
  return pieces;
}

// How far past a mitre (a turn of `turn` rad between two runs) the box of the stave at `angle`
// reaches, m: to the mitre plane everywhere on its face (whose polygon edge spans the circumference
// `stave_count` staves share), and kStaveOverlap more on the outside of the turn, where its
// straight continuation lies in the next run's wall. On the inside it would stand in the pipe: there
// the face's far edge passes the mitre by (face width) x tan(turn / 2), a fraction of a mm in the
// next run's wall depth at the chord bound.
double MitreReach(double angle, double turn, double radius, int stave_count) {
  const double lateral = radius * std::sin(angle);  // of the face's centre, left of the axis
  const double spread = radius * std::tan(kPi / stave_count) * std::fabs(std::cos(angle));
  // A face point `l` left of the axis meets the mitre plane l tan(turn / 2) short of the vertex.
  const double t = std::tan(turn / 2);
  const double reach = std::max(-(lateral - spread) * t, -(lateral + spread) * t);
  return std::sin(angle) * turn <= 1e-12 ? reach + kStaveOverlap : reach;
}

// Centre and half-length along its run of a straight piece's boxes; (x0, y0)-(x1, y1) are the
// piece's ends on the centre line.
struct Span {
  double centre_x, centre_y, heading, half_length;
};
Span StraightSpan(const Run& run, const Piece& piece, double ext0, double ext1) {
  const double c = std::cos(run.start.heading), sn = std::sin(run.start.heading);
  const double a = run.Along(piece.s0), b = run.Along(piece.s1);
  const double x0 = run.start.x + a * c, x1 = run.start.x + b * c;
  const double y0 = run.start.y + a * sn, y1 = run.start.y + b * sn;
  return {(x0 + x1) / 2 + c * (ext1 - ext0) / 2, (y0 + y1) / 2 + sn * (ext1 - ext0) / 2, run.start.heading,
          (b - a) / 2 + (ext0 + ext1) / 2};
}

// The rotation `q` (w x y z) followed by one of `yaw` about world z.
std::array<double, 4> YawTimes(double yaw, const std::array<double, 4>& q) {
  const double w = std::cos(yaw / 2), z = std::sin(yaw / 2);
  return {w * q[0] - z * q[3], w * q[1] - z * q[2], w * q[2] + z * q[1], w * q[3] + z * q[0]};
}

// The quat attribute of YawTimes(yaw, q); `unyawed` for a zero yaw, so a straight pipe's text stays
// exactly what it was.
std::string Yawed(double yaw, const std::array<double, 4>& q, const std::string& unyawed) {
  if (yaw == 0.0) return unyawed;
  const std::array<double, 4> r = YawTimes(yaw, q);
  return "quat=\"" + MjcfNumber(r[0]) + " " + MjcfNumber(r[1]) + " " + MjcfNumber(r[2]) + " " +
         MjcfNumber(r[3]) + "\"";
}

// A box of the wall at `angle` around the axis (0 at the bottom, toward the left of the run) along
// `piece`: its inner face on the plane at the piece's inradius, `half_width` around the
// circumference, `thickness` outward; `attributes` complete the geom element.
void EmitWallBox(const std::string& name, double angle, const Piece& piece, double half_width,
                 double thickness, const PipeLayout& layout, const std::vector<Run>& runs,
                 const std::string& attributes, std::ostream& out) {
  double centre_x, centre_y, centre_r, half_length;
  std::string quat;
  if (piece.straight()) {
    const double ext0 =
        piece.turn0 != 0.0 ? MitreReach(angle, piece.turn0, piece.r0, layout.stave_count) : piece.ext0;
    const double ext1 =
        piece.turn1 != 0.0 ? MitreReach(angle, piece.turn1, piece.r0, layout.stave_count) : piece.ext1;
    const Span span = StraightSpan(runs[piece.run], piece, ext0, ext1);
    centre_r = piece.r0 + thickness / 2;
    // The centre's offset to the left of the run, turned into the world by the run's heading.
    const double left = centre_r * std::sin(angle);
    centre_x = span.centre_x - left * std::sin(span.heading);
    centre_y = span.centre_y + left * std::cos(span.heading);
    half_length = span.half_length;
    const double roll = (angle + kPi) / 2;  // local z radially outward
    quat = Yawed(span.heading, {std::cos(roll), std::sin(roll), 0.0, 0.0}, QuatAboutX(angle + kPi));
  } else {  // the reducer's taper, on the entry straight
    // In the plane of x and the radial direction: the inner face's unit direction (ux, ur), the
    // outward normal (-ur, ux), the extended face's ends a and b.
    const double run = piece.s1 - piece.s0, rise = piece.r1 - piece.r0;
    const double slant = std::hypot(run, rise);
    const double ux = run / slant, ur = rise / slant;
    const double ax = layout.x_start + piece.s0 - piece.ext0 * ux, ar = piece.r0 - piece.ext0 * ur;
    const double bx = layout.x_start + piece.s1 + piece.ext1 * ux, br = piece.r1 + piece.ext1 * ur;
    centre_x = (ax + bx) / 2 - ur * thickness / 2;
    centre_r = (ar + br) / 2 + ux * thickness / 2;
    centre_y = centre_r * std::sin(angle);
    half_length = slant / 2 + (piece.ext0 + piece.ext1) / 2;
    quat = QuatRollPitch(angle + kPi, -std::atan2(rise, run));  // local x along the face
  }
  out << "<geom name=\"" << name << "\" type=\"box\" pos=\"" << MjcfNumber(centre_x) << " "
      << MjcfNumber(centre_y) << " " << MjcfNumber(layout.axis_z - centre_r * std::cos(angle)) << "\" "
      << quat << " size=\"" << MjcfNumber(half_length) << " " << MjcfNumber(half_width) << " "
      << MjcfNumber(thickness / 2) << "\" " << attributes << "/>\n";
}

// The name of piece p of a wall of `pieces` pieces: `base` alone when it is whole.
std::string PieceName(const std::string& base, std::size_t p, std::size_t pieces) {
  return pieces == 1 ? base : base + "_" + std::to_string(p);
}

// The patch holding s along the pipe, or nullptr; patches.size() is returned in *index then.
const FrictionPatch* PatchAt(const PipeOptions& pipe, double s, std::size_t* index) {
  for (*index = 0; *index < pipe.friction_patches.size(); ++*index) {
    const FrictionPatch& patch = pipe.friction_patches[*index];
    if (s > patch.start_m && s < patch.start_m + patch.length_m) return &patch;
  }
  return nullptr;
}

// A box the feet stand on (the platforms, the entrance's bed): ground contact, `friction`.
// `orientation` is a quat attribute or empty.
void EmitGroundBox(const char* name, const std::string& pos, const std::string& orientation,
                   const std::string& half_size, double friction, std::ostringstream& out) {
  out << "<geom name=\"" << name << "\" type=\"box\" pos=\"" << pos << "\" "
      << (orientation.empty() ? "" : orientation + " ") << "size=\"" << half_size << "\" group=\""
      << kGroupWorldVisible << "\" contype=\"0\" conaffinity=\"" << kContactDefault << "\" " << kWorldContact
      << " " << Friction(friction) << "/>\n";
}

// The pipe world: the world body's geoms into `out`; with a bend, the runs past its start as static
// bodies into `static_bodies` (emitted after the robot's, so the robot's body ids are those of every
// world) and their <exclude> pairs into `excludes`.
void EmitPipe(const PipeOptions& pipe, const PipeLayout& layout, std::ostringstream& out,
              std::ostringstream& static_bodies, std::ostringstream& excludes) {
  const std::string platform_size =
      MjcfNumber(pipe.platform_length / 2) + " " + MjcfNumber(pipe.platform_width / 2) + " 0.05";
  EmitGroundBox(kPlatformGeom, "0 0 -0.05", "", platform_size, pipe.platform_friction, out);

  // Without the bed the wall's curved underside left a gap above the platform beside the bottom
  // (0.025 m at |y| = 0.14 m, where the feet step, for r 0.3 m; wider as r shrinks) with nothing
  // under the pipe beyond the platform's edge: a hind foot climbing the step slid in under the
  // wall and the leg dropped into the void (15 of 16 teacher trials at r 0.3 m ended under the
  // platform). Its top stays under the inner bottom so that the floor the feet walk on is the staves'.
  const double bed_top = pipe.entrance_height - kPipeBedBelowFloor;
  if (bed_top > 0.0) {
    const double bed_half_length = std::min(kPipeBedLength, pipe.length) / 2;
    const double bed_bottom = -0.1;  // the platform's
    const std::string bed_pos =
        MjcfNumber(layout.x_start + bed_half_length) + " 0 " + MjcfNumber((bed_top + bed_bottom) / 2);
    const std::string bed_size = MjcfNumber(bed_half_length) + " " +
                                 MjcfNumber(pipe.radius + pipe.wall_thickness) + " " +
                                 MjcfNumber((bed_top - bed_bottom) / 2);
    EmitGroundBox(kPipeBedGeom, bed_pos, "", bed_size, pipe.platform_friction, out);
  }

  // Beyond the exit the robot walks onto level ground, not over an edge: a trial succeeds when the
  // base passes the exit, and a robot whose front feet step off a drop falls just before that.
  // After a bend it lies in the exit's direction.
  const CentrelinePose exit = layout.centreline.PoseAt(pipe.length);
  const bool bent = layout.centreline.has_bend();
  const double reach = pipe.platform_length / 2;
  const std::string exit_xy = bent ? MjcfNumber(exit.x + std::cos(exit.heading) * reach) + " " +
                                         MjcfNumber(exit.y + std::sin(exit.heading) * reach)
                                   : MjcfNumber(layout.x_end + reach) + " 0";
  EmitGroundBox(kExitPlatformGeom, exit_xy + " " + MjcfNumber(layout.axis_z - layout.exit_radius - 0.05),
                bent ? Yawed(exit.heading, {1.0, 0.0, 0.0, 0.0}, "") : "", platform_size,
                pipe.platform_friction, out);

  // The wall's sections (straight, the reducer's taper, straight; or straight, the bend's chords,
  // straight), and the floor's pieces, also cut where a friction patch begins or ends.
  const std::vector<Run> runs = RunsOf(pipe, layout);
  std::vector<double> section_cuts = {0.0, pipe.length};
  if (layout.has_reducer()) {
    section_cuts.push_back(pipe.reducer.start_m);
    section_cuts.push_back(pipe.reducer.start_m + pipe.reducer.length_m);
  }
  std::vector<double> floor_cuts = section_cuts;
  for (const FrictionPatch& patch : pipe.friction_patches) {
    floor_cuts.push_back(patch.start_m);
    floor_cuts.push_back(patch.start_m + patch.length_m);
  }
  const std::vector<Piece> sections = PiecesBetween(section_cuts, pipe, layout, runs);
  const std::vector<Piece> floor_pieces = PiecesBetween(floor_cuts, pipe, layout, runs);

  const int n = layout.stave_count;
  const double widest = std::max(layout.radius, layout.exit_radius);
  // Each stave is widened past the polygon's corner into its neighbours' wall (never into the
  // pipe: the polygon is convex). Butted edge to edge, a foot that sinks into the soft contact at
  // a junction is nearer a stave's side face than its top and is pushed out sideways, down
  // between the two boxes, where it sticks and trips the robot (measured: a flat-ground walker
  // fell within 0.5 m of every wide-pipe entrance, a foot with -120 N vertical contact force).
  const double half_width = widest * std::tan(kPi / n) + kStaveOverlap;
  const int floor_reach = n / 8;  // staves either side of the bottom one that touch the feet
  const int floor_bits = kContactFoot | (pipe.body_floor_contact ? kContactBody : 0);
  const bool duct = pipe.wall_collision == PipeOptions::WallCollision::kDuct;
  const auto collision = [](int conaffinity, double friction, int group = kGroupPipeCollision) {
    return "group=\"" + std::to_string(group) + "\" contype=\"0\" conaffinity=\"" +
           std::to_string(conaffinity) + "\" " + kWorldContact + " " + Friction(friction);
  };
  // Past a bend's start the depth rays see the staves themselves (the depth cylinders end there):
  // copies for the rays, as the reducer has, would double the geoms every contact pair and ray
  // is tested against.
  const auto group_of = [bent](const Piece& piece) {
    return bent && piece.run > 0 ? kGroupPipeDepth : kGroupPipeCollision;
  };
  // MuJoCo 2.2.2's broadphase then pairs the robot with the runs near it only, not with all ~500
  // staves in every step; the runs are excluded from each other (and the world body), or every pair
  // of them would be tested geom by geom (docs/sim.md, "A bend's runs are static bodies").
  std::vector<std::ostringstream> run_bodies(bent ? runs.size() : 0);
  const auto body_of = [&](const Piece& piece) -> std::ostream& {
    return bent && piece.run > 0 ? run_bodies[piece.run] : out;
  };
  for (int k = 0; k < n; ++k) {
    // Stave k sits at angle a from the bottom; its local z points radially outward.
    const double a = 2 * kPi * k / n;
    const bool floor = k <= floor_reach || n - k <= floor_reach;
    if (duct && !floor) continue;
    const std::string stave = "stave" + std::to_string(k);
    const std::vector<Piece>& pieces = floor ? floor_pieces : sections;
    for (std::size_t p = 0; p < pieces.size(); ++p) {
      std::size_t index = 0;
      const FrictionPatch* patch = floor ? PatchAt(pipe, (pieces[p].s0 + pieces[p].s1) / 2, &index) : nullptr;
      if (!patch) {
        EmitWallBox(
            PieceName(stave, p, pieces.size()), a, pieces[p], half_width, pipe.wall_thickness, layout, runs,
            collision(floor ? floor_bits : kContactBody, pipe.friction_static, group_of(pieces[p])),
            body_of(pieces[p]));
        continue;
      }
      std::string attributes = collision(floor_bits, patch->friction, group_of(pieces[p]));
      if (patch->solref_timeconst > 0.0)
        attributes += " solref=\"" + MjcfNumber(patch->solref_timeconst) + " 1\"";
      EmitWallBox(kFrictionPatchGeomPrefix + std::to_string(index) + "_" + stave + "_" + std::to_string(p), a,
                  pieces[p], half_width, pipe.wall_thickness, layout, runs, attributes, body_of(pieces[p]));
    }
  }

  if (duct) {
    // Side walls with inner faces at y = +-r over the whole height, roof with its underside at the
    // crown; only trunk/head/hips/thighs touch them.
    const double t = pipe.wall_thickness;
    for (std::size_t p = 0; p < sections.size(); ++p) {
      const Piece& section = sections[p];
      const std::string suffix = sections.size() == 1 ? "" : "_" + std::to_string(p);
      if (!section.straight()) {
        const double reach = std::max(section.r0, section.r1) + t;
        const std::string attributes = collision(kContactBody, pipe.friction_static);
        std::ostream& body = body_of(section);
        EmitWallBox("duct_left" + suffix, kPi / 2, section, reach, t, layout, runs, attributes, body);
        EmitWallBox("duct_right" + suffix, -kPi / 2, section, reach, t, layout, runs, attributes, body);
        EmitWallBox("duct_roof" + suffix, kPi, section, reach, t, layout, runs, attributes, body);
        continue;
      }
      const double r = section.r0;
      const Span span = StraightSpan(runs[section.run], section, section.ext0, section.ext1);
      const struct {
        const char* name;
        double y, z, half_y, half_z;
      } boxes[] = {{"duct_left", r + t / 2, layout.axis_z, t / 2, r + t},
                   {"duct_right", -(r + t / 2), layout.axis_z, t / 2, r + t},
                   {"duct_roof", 0.0, layout.axis_z + r + t / 2, r + t, t / 2}};
      for (const auto& box : boxes) {
        out << "<geom name=\"" << box.name << suffix << "\" type=\"box\" pos=\"" << MjcfNumber(span.centre_x)
            << " " << MjcfNumber(box.y) << " " << MjcfNumber(box.z) << "\" size=\""
            << MjcfNumber(span.half_length) << " " << MjcfNumber(box.half_y) << " " << MjcfNumber(box.half_z)
            << "\" " << collision(kContactBody, pipe.friction_static) << "/>\n";
      }
    }
  }

  for (std::size_t j = 1; j < run_bodies.size(); ++j) {
    static_bodies << "<body name=\"" << kPipeRunBodyPrefix << j << "\">\n" << run_bodies[j].str() << "</body>\n";
    excludes << "<exclude body1=\"world\" body2=\"" << kPipeRunBodyPrefix << j << "\"/>\n";
    for (std::size_t i = 1; i < j; ++i) {
      excludes << "<exclude body1=\"" << kPipeRunBodyPrefix << i << "\" body2=\"" << kPipeRunBodyPrefix << j
               << "\"/>\n";
    }
  }

  // Depth-only exact cylinders (inner and outer wall surface) over each straight section up to a
  // bend (a reducer's transition is a cone, which the ray caster intersects itself); they collide
  // with nothing. mj_ray from inside a cylinder returns the far wall, which is what makes the inner one exact.
  struct DepthCylinders {
    const Piece* section;
    const char* inner_name;
    const char* outer_name;
  };
  std::vector<DepthCylinders> straight_sections = {
      {&sections.front(), kPipeDepthInnerGeom, kPipeDepthOuterGeom}};
  if (layout.has_reducer()) {
    straight_sections.push_back({&sections.back(), kPipeDepthExitInnerGeom, kPipeDepthExitOuterGeom});
  }
  for (const DepthCylinders& straight : straight_sections) {
    const double r = straight.section->r0;
    const Span cylinders = StraightSpan(runs[straight.section->run], *straight.section, 0.0, 0.0);
    const struct {
      const char* name;
      double radius;
    } depth_cylinders[] = {{straight.inner_name, r}, {straight.outer_name, r + pipe.wall_thickness}};
    for (const auto& cylinder : depth_cylinders) {
      out << "<geom name=\"" << cylinder.name << "\" type=\"cylinder\" pos=\""
          << MjcfNumber(cylinders.centre_x) << " 0 " << MjcfNumber(layout.axis_z)
          << "\" quat=\"0.70710678118654757 0 0.70710678118654757 0\" size=\"" << MjcfNumber(cylinder.radius)
          << " " << MjcfNumber(cylinders.half_length) << "\" group=\"" << kGroupPipeDepth
          << "\" contype=\"0\" conaffinity=\"0\"/>\n";
    }
  }

  for (std::size_t i = 0; i < layout.obstacles.size(); ++i) {
    const ObstacleBox box = ObstacleBoxOf(pipe, layout, layout.obstacles[i]);
    out << "<geom name=\"" << kObstacleGeomPrefix << i << "\" type=\"box\" pos=\"" << MjcfNumber(box.pos[0])
        << " " << MjcfNumber(box.pos[1]) << " " << MjcfNumber(box.pos[2]) << "\" quat=\""
        << MjcfNumber(box.quat[0]) << " " << MjcfNumber(box.quat[1]) << " " << MjcfNumber(box.quat[2]) << " "
        << MjcfNumber(box.quat[3]) << "\" size=\"" << MjcfNumber(box.half_size[0]) << " "
        << MjcfNumber(box.half_size[1]) << " " << MjcfNumber(box.half_size[2]) << "\" group=\""
        << kGroupWorldVisible << "\" contype=\"0\" conaffinity=\"" << kContactDefault << "\" "
        << kWorldContact << " " << Friction(pipe.friction_static) << "/>\n";
  }
}

}  // namespace

PipeLayout LayOutPipe(const PipeOptions& pipe, std::uint64_t seed) {
  PipeLayout layout;
  layout.radius = pipe.radius;
  layout.axis_z = pipe.entrance_height + pipe.radius;
  layout.x_start = pipe.platform_length / 2;
  layout.x_end = layout.x_start + pipe.length;
  layout.reducer_start_x = layout.reducer_end_x = layout.x_end;
  layout.exit_radius = pipe.radius;
  if (pipe.reducer.enabled) {
    layout.reducer_start_x = layout.x_start + pipe.reducer.start_m;
    layout.reducer_end_x = layout.x_start + (pipe.reducer.start_m + pipe.reducer.length_m);
    layout.exit_radius = pipe.reducer.exit_radius;
  }
  // One polygon for the whole pipe, so that stave k of every section faces the same way.
  layout.stave_count = StaveCount(std::max(pipe.radius, layout.exit_radius), pipe.max_chord_error);
  layout.floor_stave_count = layout.stave_count / 4 + 1;
  layout.centreline = PipeCentreline(pipe);
  layout.bend_segments = BendSegments(layout.centreline, pipe.max_chord_error);
  layout.obstacles.resize(pipe.obstacles.count);
  DrawObstacles(pipe, seed, &layout);
  return layout;
}

void DrawObstacles(const PipeOptions& pipe, std::uint64_t seed, PipeLayout* layout) {
  internal::SeededRandom random(seed, internal::RandomStream::kWorldLayout);
  const auto& o = pipe.obstacles;
  const bool bent = layout->centreline.has_bend();
  const double transition_start =
      bent ? layout->x_start + layout->centreline.bend_start() : layout->reducer_start_x;
  const double transition = bent ? layout->centreline.bend_end() - layout->centreline.bend_start()
                                 : layout->reducer_end_x - layout->reducer_start_x;
  for (Obstacle& obstacle : layout->obstacles) {
    obstacle.height = random.Uniform(o.height_min, o.height_max);
    obstacle.length = random.Uniform(o.length_min, o.length_max);
    obstacle.width = o.width;
    if (transition <= 0.0) {
      obstacle.x = random.Uniform(layout->x_start + obstacle.length / 2, layout->x_end - obstacle.length / 2);
    } else {
      // Uniform over the straight parts: centres closer to the transition (the reducer's or the
      // bend) than half a length are cut out of the range (ReadPipe checks that some remain).
      const double cut = transition + obstacle.length;
      obstacle.x =
          random.Uniform(layout->x_start + obstacle.length / 2, layout->x_end - obstacle.length / 2 - cut);
      if (obstacle.x > transition_start - obstacle.length / 2) obstacle.x += cut;
    }
    obstacle.angle = random.Uniform(-kPi, kPi);
  }
}

ObstacleBox ObstacleBoxOf(const PipeOptions& pipe, const PipeLayout& layout, const Obstacle& obstacle) {
  // The box reaches `sag` past the circle so that its flat base leaves no gap on the curved
  // wall (sagitta of its width plus the polygon's chord error).
  const double half_w = obstacle.width / 2;
  const double radius = layout.RadiusAt(obstacle.x);  // obstacles stand in the straight parts
  const double sag = radius - std::sqrt(radius * radius - half_w * half_w) + pipe.max_chord_error;
  const double centre = radius - obstacle.height / 2 + sag / 2;
  // Its local z points radially outward: rotated by angle + pi about the pipe axis (world x before
  // a bend).
  const double half_turn = (obstacle.angle + kPi) / 2;
  ObstacleBox box;
  box.pos = {obstacle.x, centre * std::sin(obstacle.angle),
             layout.axis_z - centre * std::cos(obstacle.angle)};
  box.quat = {std::cos(half_turn), std::sin(half_turn), 0.0, 0.0};
  const double s = obstacle.x - layout.x_start;
  if (layout.centreline.has_bend() && s > layout.centreline.bend_start()) {
    // On the exit straight: the same box about its axis, turned with it.
    const CentrelinePose at = layout.centreline.PoseAt(s);
    const double left = box.pos[1];
    box.pos[0] = at.x - left * std::sin(at.heading);
    box.pos[1] = at.y + left * std::cos(at.heading);
    box.quat = YawTimes(at.heading, box.quat);
  }
  box.half_size = {obstacle.length / 2, half_w, (obstacle.height + sag) / 2};
  return box;
}

double PipeLayout::RadiusAt(double x) const {
  if (x <= reducer_start_x) return radius;
  if (x >= reducer_end_x) return exit_radius;
  return radius + (exit_radius - radius) * (x - reducer_start_x) / (reducer_end_x - reducer_start_x);
}

int BendSegments(const PipeCentreline& centreline, double max_chord_error) {
  if (!centreline.has_bend()) return 0;
  // A chord of an arc of radius R through angle d lies R (1 - cos(d / 2)) inside it at its middle.
  const double max_angle = 2 * std::acos(1.0 - max_chord_error / centreline.bend_radius());
  return static_cast<int>(std::ceil(std::abs(centreline.bend_angle()) / max_angle));
}

int StaveCount(double radius, double max_chord_error) {
  // Corner of a regular n-gon with inradius r lies at r / cos(pi / n).
  const double max_half_angle = std::acos(radius / (radius + max_chord_error));
  const int needed = static_cast<int>(std::ceil(kPi / max_half_angle));
  return std::max(8, (needed + 7) / 8 * 8);
}

SceneMjcf GenerateSceneMjcf(const Scenario& scenario, const common::RobotModel& robot) {
  const RobotMjcf robot_mjcf = GenerateRobotMjcf(robot, scenario.robot.joints);
  SceneMjcf scene;
  std::ostringstream world, static_bodies, excludes;
  if (scenario.world == WorldType::kFlat) {
    EmitFlat(scenario.flat, world);
  } else {
    scene.has_pipe = true;
    scene.pipe = LayOutPipe(scenario.pipe, scenario.seed);
    EmitPipe(scenario.pipe, scene.pipe, world, static_bodies, excludes);
  }

  std::ostringstream xml;
  // Menagerie go2.xml solver settings (elliptic cones, impratio 100); solver and tolerance from the scenario.
  xml << "<mujoco model=\"burrow_go2\">\n"
      << "<compiler angle=\"radian\"/>\n"
      << "<option timestep=\"" << MjcfNumber(scenario.timestep) << "\" cone=\"elliptic\" impratio=\"100\""
      << " solver=\"" << (scenario.solver == Scenario::Solver::kConjugateGradient ? "CG" : "Newton")
      << "\" tolerance=\"" << MjcfNumber(scenario.solver_tolerance) << "\"/>\n"
      << "<worldbody>\n"
      << world.str() << robot_mjcf.body << static_bodies.str() << "</worldbody>\n"
      << (excludes.tellp() > 0 ? "<contact>\n" + excludes.str() + "</contact>\n" : "")
      << "<actuator>\n"
      << robot_mjcf.actuators << "</actuator>\n"
      << "<sensor>\n"
      << robot_mjcf.sensors << "</sensor>\n"
      << "</mujoco>\n";
  scene.xml = xml.str();
  return scene;
}

}  // namespace burrow::sim
