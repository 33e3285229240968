#include "sim/render/scene_mesh.h"

#include <GL/glu.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <stdexcept>

#include "sim/render/scene_layout.h"

namespace gtrs::render {

namespace {

using core::Vec2;

// Palette. The sun shines from the south-west, high: every face gets
// ambient + diffuse by its normal, so boxes read as 3-D.
constexpr Rgb kGrass{92, 114, 74}, kAsphalt{70, 70, 74}, kJunction{76, 76, 80},
    kCarpark{96, 96, 100};
constexpr Rgb kPaint{226, 226, 222}, kGlass{38, 52, 66}, kTyre{24, 24, 24}, kPole{118, 118, 120};
constexpr Rgb kHead{32, 32, 32}, kSkin{214, 170, 140}, kFrame{40, 40, 44};
constexpr Rgb kSkyTop{118, 162, 218}, kSkyHorizon{206, 216, 228};
constexpr double kSun[3] = {0.3638, 0.4851, 0.7952};  // unit vector towards the sun
constexpr double kAmbient = 0.55, kDiffuse = 0.45;

Rgb Shade(Rgb c, const double n[3]) {
  const double d = std::max(0.0, n[0] * kSun[0] + n[1] * kSun[1] + n[2] * kSun[2]);
  const double f = kAmbient + kDiffuse * d;
  auto s = [f](uint8_t v) { return static_cast<uint8_t>(std::min(255.0, std::round(v * f))); };
  return {s(c.r), s(c.g), s(c.b)};
}

const double kUp[3] = {0.0, 0.0, 1.0};

Rgb HashColor(const std::string& id, const Rgb* palette, size_t n) {
  return palette[HashString(id) % n];
}

constexpr Rgb kCarColours[] = {{200, 200, 204}, {30, 30, 34},    {150, 20, 24}, {24, 54, 120},
                               {235, 235, 235}, {110, 112, 118}, {20, 90, 60},  {190, 150, 40},
                               {90, 60, 40},    {60, 120, 170}};
constexpr Rgb kClothes[] = {{40, 40, 90},   {160, 40, 40}, {60, 60, 60},
                            {200, 180, 60}, {40, 110, 70}, {230, 230, 230}};

// Builds meshes relative to the origin.
class Builder {
 public:
  explicit Builder(Vec2 origin) : origin_(origin) {}

  void Flat(Mesh& m, const std::vector<Vec2>& ring, Rgb colour) {
    Tessellate(m, ring, Shade(colour, kUp));
  }

  // A strip of width w along a polyline, on the ground.
  void Strip(Mesh& m, const std::vector<Vec2>& line, double w, Rgb colour) {
    const Rgb c = Shade(colour, kUp);
    for (size_t i = 1; i < line.size(); ++i) {
      const Vec2 d = line[i] - line[i - 1];
      const double n = core::Norm(d);
      if (n < 1e-6) continue;
      const Vec2 left{-d.y / n * 0.5 * w, d.x / n * 0.5 * w};
      Quad(m, line[i - 1] - left, line[i] - left, line[i] + left, line[i - 1] + left, 0.0, c);
    }
  }

  // A hexahedron from its bottom ring (z0) and top ring (z1), each given
  // as 4 points [FL, RL, RR, FR]; faces: bottom, top, front, back, left,
  // right. `colours` per face (6) or one for all; emissive faces unshaded.
  void Hexahedron(Mesh& m, const core::Quad& bottom, double z0, const core::Quad& top, double z1,
                  const Rgb* colours, int num_colours, bool emissive = false) {
    double b[4][3], t[4][3];
    for (int i = 0; i < 4; ++i) {
      b[i][0] = bottom[i].x - origin_.x, b[i][1] = bottom[i].y - origin_.y, b[i][2] = z0;
      t[i][0] = top[i].x - origin_.x, t[i][1] = top[i].y - origin_.y, t[i][2] = z1;
    }
    double centre[3] = {0, 0, 0};
    for (int i = 0; i < 4; ++i)
      for (int k = 0; k < 3; ++k) centre[k] += (b[i][k] + t[i][k]) / 8.0;
    // Corner indices: 0 FL, 1 RL, 2 RR, 3 FR.
    const double* faces[6][4] = {{b[0], b[1], b[2], b[3]}, {t[0], t[1], t[2], t[3]},
                                 {b[3], b[0], t[0], t[3]}, {b[1], b[2], t[2], t[1]},
                                 {b[0], b[1], t[1], t[0]}, {b[2], b[3], t[3], t[2]}};
    for (int f = 0; f < 6; ++f) {
      const Rgb base = colours[num_colours == 6 ? f : 0];
      Face(m, faces[f], centre, base, emissive);
    }
  }

  void Box(Mesh& m, Vec2 centre, double heading, double length, double width, double z0, double z1,
           Rgb colour, bool emissive = false) {
    const core::Quad q = core::BoxCorners(centre, heading, 0.5 * length, 0.5 * width);
    Hexahedron(m, q, z0, q, z1, &colour, 1, emissive);
  }

  void SkyRing(Mesh& m, double radius, double height) {
    constexpr int kSegments = 48;
    for (int i = 0; i < kSegments; ++i) {
      const double a0 = 2.0 * M_PI * i / kSegments, a1 = 2.0 * M_PI * (i + 1) / kSegments;
      const double p0[3] = {radius * std::cos(a0), radius * std::sin(a0), -1.0};
      const double p1[3] = {radius * std::cos(a1), radius * std::sin(a1), -1.0};
      const double q0[3] = {p0[0], p0[1], height}, q1[3] = {p1[0], p1[1], height};
      m.Triangle(p0, p1, q1, kSkyHorizon);
      m.Triangle(p0, q1, q0, kSkyHorizon);
      // Per-vertex gradient: the top vertices take the zenith colour.
      for (int k : {2, 4, 5}) SetVertexColour(m, m.rgb.size() / 3 - 6 + k, kSkyTop);
      m.EndChunk();
    }
  }

 private:
  void Quad(Mesh& m, Vec2 a, Vec2 b, Vec2 c, Vec2 d, double z, Rgb colour) {
    const double pa[3] = {a.x - origin_.x, a.y - origin_.y, z},
                 pb[3] = {b.x - origin_.x, b.y - origin_.y, z};
    const double pc[3] = {c.x - origin_.x, c.y - origin_.y, z},
                 pd[3] = {d.x - origin_.x, d.y - origin_.y, z};
    m.Triangle(pa, pb, pc, colour);
    m.Triangle(pa, pc, pd, colour);
  }

  static void SetVertexColour(Mesh& m, size_t v, Rgb c) {
    m.rgb[v * 3] = c.r, m.rgb[v * 3 + 1] = c.g, m.rgb[v * 3 + 2] = c.b;
  }

  void Face(Mesh& m, const double* const p[4], const double centre[3], Rgb base, bool emissive) {
    double u[3], v[3], n[3];
    for (int k = 0; k < 3; ++k) u[k] = p[2][k] - p[0][k], v[k] = p[3][k] - p[1][k];
    n[0] = u[1] * v[2] - u[2] * v[1];
    n[1] = u[2] * v[0] - u[0] * v[2];
    n[2] = u[0] * v[1] - u[1] * v[0];
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (len < 1e-12) return;
    double out = 0.0;
    for (int k = 0; k < 3; ++k) n[k] /= len, out += n[k] * (p[0][k] - centre[k]);
    if (out < 0.0)
      for (double& x : n) x = -x;
    const Rgb c = emissive ? base : Shade(base, n);
    m.Triangle(p[0], p[1], p[2], c);
    m.Triangle(p[0], p[2], p[3], c);
  }

  // Any simple (or even self-touching) ring into triangles with GLU's
  // tessellator; its edge-flag callback forces plain triangles.
  void Tessellate(Mesh& m, const std::vector<Vec2>& ring, Rgb colour) {
    if (ring.size() < 3) return;
    struct State {
      Mesh* mesh;
      Rgb colour;
      std::vector<const double*> pending;
      std::deque<std::array<double, 3>> extra;  // vertices GLU creates at crossings
    } st{&m, colour, {}, {}};
    std::vector<std::array<double, 3>> pts(ring.size());
    for (size_t i = 0; i < ring.size(); ++i)
      pts[i] = {ring[i].x - origin_.x, ring[i].y - origin_.y, 0.0};
    GLUtesselator* tess = gluNewTess();
    if (!tess) throw std::runtime_error("GLU could not make a tessellator");
    using Fn = _GLUfuncptr;
    gluTessCallback(tess, GLU_TESS_BEGIN_DATA, reinterpret_cast<Fn>(+[](GLenum, void*) {}));
    gluTessCallback(tess, GLU_TESS_EDGE_FLAG_DATA, reinterpret_cast<Fn>(+[](GLboolean, void*) {}));
    gluTessCallback(tess, GLU_TESS_VERTEX_DATA, reinterpret_cast<Fn>(+[](void* v, void* user) {
                      auto* s = static_cast<State*>(user);
                      s->pending.push_back(static_cast<const double*>(v));
                      if (s->pending.size() == 3) {
                        s->mesh->Triangle(s->pending[0], s->pending[1], s->pending[2], s->colour);
                        s->pending.clear();
                      }
                    }));
    gluTessCallback(tess, GLU_TESS_END_DATA, reinterpret_cast<Fn>(+[](void* user) {
                      static_cast<State*>(user)->pending.clear();
                    }));
    gluTessCallback(
        tess, GLU_TESS_COMBINE_DATA,
        reinterpret_cast<Fn>(+[](GLdouble c[3], void* [4], GLfloat[4], void** out, void* user) {
          auto* s = static_cast<State*>(user);
          s->extra.push_back({c[0], c[1], c[2]});
          *out = s->extra.back().data();
        }));
    gluTessProperty(tess, GLU_TESS_WINDING_RULE, GLU_TESS_WINDING_NONZERO);
    gluTessNormal(tess, 0.0, 0.0, 1.0);
    gluTessBeginPolygon(tess, &st);
    gluTessBeginContour(tess);
    for (auto& p : pts) gluTessVertex(tess, p.data(), p.data());
    gluTessEndContour(tess);
    gluTessEndPolygon(tess);
    gluDeleteTess(tess);
  }

  Vec2 origin_;
};

// Bottom ring of a box section along a vehicle: s in [s0, s1] along its
// length, a fraction of its width.
core::Quad Section(const core::Pose2& pose, double s0, double s1, double half_width) {
  const double c = std::cos(pose.heading), s = std::sin(pose.heading);
  auto at = [&](double along, double left) {
    return Vec2{pose.x + c * along - s * left, pose.y + s * along + c * left};
  };
  return {at(s1, half_width), at(s0, half_width), at(s0, -half_width), at(s1, -half_width)};
}

void AddVehicle(Builder& b, Mesh& m, const ObjectNow& o) {
  const double l = std::max(o.object->length, 1.0), w = std::max(o.object->width, 0.8);
  const core::Pose2& p = o.pose;
  const Rgb body = HashColor(o.object->id, kCarColours, std::size(kCarColours));
  const double c = std::cos(p.heading), s = std::sin(p.heading);
  auto at = [&](double along, double left) {
    return Vec2{p.x + c * along - s * left, p.y + s * along + c * left};
  };
  // Wheels.
  for (double along : {0.33 * l, -0.33 * l})
    for (double side : {0.5 * w - 0.15, -0.5 * w + 0.15})
      b.Box(m, at(along, side), p.heading, 0.66, 0.28, 0.0, 0.62, kTyre);
  const bool truck = l > 6.5;
  const double h = truck ? 3.2 : 1.0;
  if (truck) {
    const core::Quad cargo = Section(p, -0.5 * l, 0.5 * l - 2.3, 0.5 * w);
    b.Hexahedron(m, cargo, 0.45, cargo, h, &body, 1);
    const core::Quad cab = Section(p, 0.5 * l - 2.2, 0.5 * l, 0.5 * w);
    const Rgb cab_faces[6] = {body, body, kGlass, body, body, body};
    b.Hexahedron(m, cab, 0.4, cab, 2.7, cab_faces, 6);
  } else {
    const core::Quad lower = Section(p, -0.5 * l, 0.5 * l, 0.5 * w);
    b.Hexahedron(m, lower, 0.3, lower, h, &body, 1);
    // The cabin leans forward: a long sloped windscreen, a steep rear window.
    const core::Quad cabin_bottom = Section(p, -0.40 * l, 0.20 * l, 0.46 * w);
    const core::Quad cabin_top = Section(p, -0.34 * l, 0.02 * l, 0.40 * w);
    const Rgb faces[6] = {kGlass, body, kGlass, kGlass, kGlass, kGlass};
    b.Hexahedron(m, cabin_bottom, h, cabin_top, 1.5, faces, 6);
  }
  // Head lamps at the front, tail lamps at the back (emissive).
  const double lamp_z0 = truck ? 0.7 : 0.62, lamp_z1 = lamp_z0 + 0.2;
  for (double side : {0.5 * w - 0.22, -0.5 * w + 0.22}) {
    b.Box(m, at(0.5 * l + 0.01, side), p.heading, 0.06, 0.34, lamp_z0, lamp_z1, {255, 248, 214},
          true);
    b.Box(m, at(-0.5 * l - 0.01, side), p.heading, 0.06, 0.34, lamp_z0, lamp_z1, {210, 24, 24},
          true);
  }
}

void AddPedestrian(Builder& b, Mesh& m, const ObjectNow& o) {
  const Rgb clothes = HashColor(o.object->id, kClothes, std::size(kClothes));
  const Vec2 c{o.pose.x, o.pose.y};
  b.Box(m, c, o.pose.heading, 0.32, 0.48, 0.0, 1.45, clothes);
  b.Box(m, c, o.pose.heading, 0.22, 0.22, 1.47, 1.74, kSkin);
}

void AddCyclist(Builder& b, Mesh& m, const ObjectNow& o) {
  const Rgb clothes = HashColor(o.object->id, kClothes, std::size(kClothes));
  const double l = std::max(o.object->length, 1.4);
  const Vec2 c{o.pose.x, o.pose.y};
  const double ch = std::cos(o.pose.heading), sh = std::sin(o.pose.heading);
  for (double along : {0.35 * l, -0.35 * l})
    b.Box(m, {c.x + ch * along, c.y + sh * along}, o.pose.heading, 0.66, 0.08, 0.0, 0.66, kTyre);
  b.Box(m, c, o.pose.heading, 0.7 * l, 0.1, 0.35, 0.9, kFrame);
  b.Box(m, {c.x - 0.1 * ch, c.y - 0.1 * sh}, o.pose.heading, 0.4, 0.45, 0.9, 1.55, clothes);
  b.Box(m, {c.x - 0.05 * ch, c.y - 0.05 * sh}, o.pose.heading, 0.22, 0.22, 1.57, 1.82, kSkin);
}

void AddStatic(Builder& b, Mesh& m, const ObjectNow& o) {
  const double l = std::max(o.object->length, 0.5), w = std::max(o.object->width, 0.5);
  const Vec2 c{o.pose.x, o.pose.y};
  b.Box(m, c, o.pose.heading, l, w, 0.0, 0.55, {230, 116, 28});
  b.Box(m, c, o.pose.heading, l, w, 0.55, 0.8, {236, 236, 236});
  b.Box(m, c, o.pose.heading, l, w, 0.8, 1.05, {230, 116, 28});
}

void AddLight(Builder& b, Mesh& m, const LightHead& head) {
  const double facing = head.facing;
  const Vec2 f{std::cos(facing), std::sin(facing)};
  b.Box(m, head.position, facing, 0.3, 0.42, kHeadBottomM, kHeadBottomM + kHeadHeightM, kHead);
  // The arm from the pole to above the head, and the head's hanger.
  const Vec2 d = head.position - head.pole;
  const double reach = core::Norm(d);
  if (reach > 0.05)
    b.Box(m, head.pole + 0.5 * d, std::atan2(d.y, d.x), reach + 0.2, 0.14, kArmHeightM - 0.07,
          kArmHeightM + 0.07, kPole);
  b.Box(m, head.position, facing, 0.08, 0.08, kHeadBottomM + kHeadHeightM, kArmHeightM, kPole);
  b.Box(m, head.pole, 0.0, 0.24, 0.24, 0.0, kArmHeightM + 0.15, kPole);
  struct Lamp {
    core::LightState state;
    Rgb on, off;
    double z;
  };
  const Lamp lamps[3] = {{core::LightState::kRed, {255, 34, 30}, {72, 26, 24}, 0.82},
                         {core::LightState::kYellow, {255, 196, 0}, {72, 62, 16}, 0.5},
                         {core::LightState::kGreen, {30, 236, 96}, {20, 62, 34}, 0.18}};
  for (const Lamp& lamp : lamps) {
    const bool lit = head.state == lamp.state;
    const double size = lit ? 0.34 : 0.26;
    const double z = kHeadBottomM + lamp.z * kHeadHeightM;
    b.Box(m, head.position + 0.17 * f, facing, 0.05, size, z - 0.5 * size, z + 0.5 * size,
          lit ? lamp.on : lamp.off, true);
  }
}

void AddZebra(Builder& b, Mesh& m, const core::Area& crossing) {
  // The crossing runs along its polygon's longest edge: bars across it.
  const auto& ring = crossing.polygon.ring;
  if (ring.size() < 3) return;
  size_t best = 0;
  double best_len = 0.0;
  for (size_t i = 0; i < ring.size(); ++i) {
    const double len = core::Norm(ring[(i + 1) % ring.size()] - ring[i]);
    if (len > best_len) best_len = len, best = i;
  }
  const Vec2 axis = (1.0 / best_len) * (ring[(best + 1) % ring.size()] - ring[best]);
  const Vec2 across{-axis.y, axis.x};
  double s_min = 1e18, s_max = -1e18, t_min = 1e18, t_max = -1e18;
  for (const Vec2& p : ring) {
    s_min = std::min(s_min, core::Dot(p, axis)), s_max = std::max(s_max, core::Dot(p, axis));
    t_min = std::min(t_min, core::Dot(p, across)), t_max = std::max(t_max, core::Dot(p, across));
  }
  const double inset = 0.1 * (t_max - t_min);
  for (double s = s_min + 0.25; s + 0.5 <= s_max; s += 1.0) {
    auto pt = [&](double ss, double tt) { return ss * axis + tt * across; };
    b.Flat(m,
           {pt(s, t_min + inset), pt(s + 0.5, t_min + inset), pt(s + 0.5, t_max - inset),
            pt(s, t_max - inset)},
           kPaint);
  }
}

}  // namespace

void Mesh::Triangle(const double a[3], const double b[3], const double c[3], Rgb color) {
  for (const double* p : {a, b, c}) {
    xyz.insert(xyz.end(),
               {static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])});
    rgb.insert(rgb.end(), {color.r, color.g, color.b});
  }
}

void Mesh::EndChunk() {
  const uint32_t first = chunks.empty() ? 0 : chunks.back().first + chunks.back().count;
  const uint32_t end = static_cast<uint32_t>(triangles());
  if (end == first) return;
  Chunk c;
  c.first = first;
  c.count = end - first;
  float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
  for (size_t v = first * 3; v < end * 3; ++v)
    for (int k = 0; k < 3; ++k)
      lo[k] = std::min(lo[k], xyz[v * 3 + k]), hi[k] = std::max(hi[k], xyz[v * 3 + k]);
  float r2 = 0;
  for (int k = 0; k < 3; ++k) c.centre[k] = 0.5f * (lo[k] + hi[k]);
  for (size_t v = first * 3; v < end * 3; ++v) {
    float d2 = 0;
    for (int k = 0; k < 3; ++k)
      d2 += (xyz[v * 3 + k] - c.centre[k]) * (xyz[v * 3 + k] - c.centre[k]);
    r2 = std::max(r2, d2);
  }
  c.radius = std::sqrt(r2);
  chunks.push_back(c);
}

SceneMesh BuildSceneMesh(const core::Scene& scene, const MeshOptions& options) {
  SceneMesh out;
  out.origin = {scene.ego.pose.x, scene.ego.pose.y};
  Builder b(out.origin);
  const double far = options.far_m;
  const Vec2 o = out.origin;
  Mesh& g = out.ground;
  b.Flat(g,
         {{o.x - far, o.y - far},
          {o.x + far, o.y - far},
          {o.x + far, o.y + far},
          {o.x - far, o.y + far}},
         kGrass);
  g.EndChunk();
  const core::Map& map = scene.map;
  for (const core::Area& a : map.drivable_areas) b.Flat(g, a.polygon.ring, kCarpark), g.EndChunk();
  for (const core::Area& a : map.carparks) b.Flat(g, a.polygon.ring, kCarpark), g.EndChunk();
  for (const core::Lane& l : map.lanes) b.Flat(g, l.polygon.ring, kAsphalt), g.EndChunk();
  for (const core::Roadblock& r : map.roadblocks) b.Flat(g, r.polygon.ring, kAsphalt), g.EndChunk();
  for (const core::Area& a : map.intersections) b.Flat(g, a.polygon.ring, kJunction), g.EndChunk();
  for (const core::Area& a : map.crosswalks) AddZebra(b, g, a), g.EndChunk();
  for (const Marking& mk : LaneMarkings(map))
    for (const auto& piece : MarkingPieces(mk))
      b.Strip(g, piece, kMarkingWidthM, kPaint), g.EndChunk();

  Mesh& s = out.solid;
  // The sky ring in slices, so that each camera draws the part it faces.
  b.SkyRing(s, 0.9 * far, 0.5 * far);
  if (options.buildings)
    for (const Building& bd : Buildings(map, o, options.map_radius_m)) {
      const Rgb facade{bd.rgb[0], bd.rgb[1], bd.rgb[2]};
      b.Box(out.solid, bd.center, 0.0, bd.length, bd.width, 0.0, bd.height, facade);
      // Window bands, one per storey, slightly proud of the facade.
      for (double z = 1.2; z + 1.4 < bd.height; z += 3.0)
        b.Box(out.solid, bd.center, 0.0, bd.length + 0.06, bd.width + 0.06, z, z + 1.3,
              {static_cast<uint8_t>(facade.r / 3), static_cast<uint8_t>(facade.g / 3),
               static_cast<uint8_t>(facade.b / 3 + 20)});
      s.EndChunk();
    }
  for (const LightHead& h : LightHeads(scene)) AddLight(b, s, h), s.EndChunk();
  for (const ObjectNow& on : ObjectsNow(scene)) {
    switch (on.object->type) {
      case core::ObjectType::kVehicle:
        AddVehicle(b, out.solid, on);
        break;
      case core::ObjectType::kPedestrian:
        AddPedestrian(b, out.solid, on);
        break;
      case core::ObjectType::kBicycle:
        AddCyclist(b, out.solid, on);
        break;
      case core::ObjectType::kStatic:
        AddStatic(b, out.solid, on);
        break;
    }
    s.EndChunk();
  }
  return out;
}

}  // namespace gtrs::render
