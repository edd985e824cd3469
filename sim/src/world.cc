#include "intentsim/sim/world.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <new>
#include <stdexcept>
#include <string>

#include "bullet_convert.h"
#include "check.h"

namespace intentsim::sim {
namespace {

using bullet::ToBt;
using bullet::ToEigen;

// Broadphase groups. Human links take part in no broadphase pair unless they push objects, so
// posing them never creates pairs; queries filter in their own callbacks.
constexpr int kStaticGroup = 1;
constexpr int kGoalGroup = 2;
constexpr int kHumanGroup = 4;

// Bullet's default allocator zero-fills the block malloc returned without looking at it: out of
// memory it writes through a null pointer (a segfault in btDefaultCollisionConfiguration under
// `ulimit -v`). Its replacement throws std::bad_alloc naming the size, which the commands report
// (exit 1). Blocks are zero-filled like Bullet's, so nothing Bullet computes changes.
class BulletOutOfMemory : public std::bad_alloc {
 public:
  explicit BulletOutOfMemory(std::size_t bytes) {
    std::snprintf(what_, sizeof(what_), "Bullet, the physics engine, could not allocate %zu bytes",
                  bytes);
  }
  const char* what() const noexcept override { return what_; }

 private:
  char what_[96];  // no allocation while out of memory
};

void* BulletAllocate(std::size_t size, int alignment) {
  void* block = nullptr;
  const std::size_t align = std::max<std::size_t>(alignment, alignof(std::max_align_t));
  if (posix_memalign(&block, align, std::max<std::size_t>(size, 1)) != 0) {
    throw BulletOutOfMemory(size);
  }
  std::memset(block, 0, size);
  return block;
}

void BulletFree(void* block) { std::free(block); }

// Before the first Bullet object (World is the only code that makes them), so that every block
// Bullet frees came from BulletAllocate.
void InstallBulletAllocator() {
  static std::once_flag once;
  std::call_once(once, [] { btAlignedAllocSetCustomAligned(BulletAllocate, BulletFree); });
}

// The goals of a scene with up to this many are added to the broadphase at the world origin and
// moved to their poses by ResetState, as the World always did: the pairs they form there with
// each other (n^2 / 2) are dropped over the first steps, and the order of Bullet's pair cache
// that leaves is part of every recording's bytes (the MoGaze room, two_tables). A larger scene's
// goals are added at their poses: at the origin 10,000 goals would form 5e7 pairs (4 GB, a
// minute).
constexpr int kGoalsAddedAtOrigin = 64;

// Collision margin: Bullet keeps it inside box and cylinder extents, so faces stay exact; it must
// stay below the half thickness of thin shapes (plates, boards).
btScalar MarginFor(const Eigen::Vector3d& half_extents) {
  return static_cast<btScalar>(std::min(0.002, 0.25 * half_extents.minCoeff()));
}

// User index of a collision object: the scene body index (>= 0) or -1 - joint for human links.
int HumanCode(int joint) { return -1 - joint; }

// A primitive of a collision object, for exact ray casts (Bullet's GJK/sub-simplex casts land
// millimetres off curved surfaces).
struct Primitive {
  enum class Type { kBox, kCylinder, kSphere };
  Type type = Type::kBox;
  Eigen::Vector3d half = Eigen::Vector3d::Zero();  // box: half extents; cylinder: (r, r, L/2)
  Eigen::Isometry3d X_OS = Eigen::Isometry3d::Identity();  // in the collision object's frame
};

// Entry of the ray p + t v (v unit, shape frame) into a primitive: t in (0, t_max) and the
// outward normal there. A ray starting inside a primitive does not hit it.
bool RayEntry(const Primitive& s, const Eigen::Vector3d& p, const Eigen::Vector3d& v, double t_max,
              double* t_out, Eigen::Vector3d* n_out) {
  const Eigen::Vector3d& h = s.half;
  if (s.type == Primitive::Type::kSphere) {
    const double r = h.x();
    const double b = p.dot(v), c = p.squaredNorm() - r * r;
    if (c <= 0) return false;
    const double disc = b * b - c;
    if (disc < 0) return false;
    const double t = -b - std::sqrt(disc);
    if (t <= 0 || t >= t_max) return false;
    *t_out = t;
    *n_out = (p + t * v) / r;
    return true;
  }
  if (s.type == Primitive::Type::kBox) {
    if ((p.array().abs() < h.array()).all()) return false;
    double t0 = 0, t1 = t_max;
    int axis = -1;
    for (int i = 0; i < 3; ++i) {
      if (std::abs(v[i]) < 1e-15) {
        if (std::abs(p[i]) > h[i]) return false;
        continue;
      }
      double a = (-h[i] - p[i]) / v[i], b = (h[i] - p[i]) / v[i];
      if (a > b) std::swap(a, b);
      if (a > t0) {
        t0 = a;
        axis = i;
      }
      t1 = std::min(t1, b);
      if (t0 > t1) return false;
    }
    if (axis < 0 || t0 <= 0) return false;
    *t_out = t0;
    *n_out = Eigen::Vector3d::Zero();
    (*n_out)[axis] = v[axis] > 0 ? -1.0 : 1.0;
    return true;
  }
  // Cylinder about local z: radius h.x(), half length h.z().
  const double r = h.x(), hz = h.z();
  if (p.head<2>().squaredNorm() < r * r && std::abs(p.z()) < hz) return false;
  double best = t_max;
  bool found = false;
  // Side.
  const double a = v.x() * v.x() + v.y() * v.y();
  if (a > 1e-15) {
    const double b = p.x() * v.x() + p.y() * v.y();
    const double c = p.x() * p.x() + p.y() * p.y() - r * r;
    const double disc = b * b - a * c;
    if (disc >= 0) {
      const double t = (-b - std::sqrt(disc)) / a;
      if (t > 0 && t < best && std::abs(p.z() + t * v.z()) <= hz) {
        best = t;
        found = true;
        const Eigen::Vector3d q = p + t * v;
        *n_out = Eigen::Vector3d(q.x(), q.y(), 0) / r;
      }
    }
  }
  // Caps.
  if (std::abs(v.z()) > 1e-15) {
    for (double side : {-1.0, 1.0}) {
      const double t = (side * hz - p.z()) / v.z();
      if (t > 0 && t < best && (p + t * v).head<2>().squaredNorm() <= r * r && side * v.z() < 0) {
        best = t;
        found = true;
        *n_out = Eigen::Vector3d(0, 0, side);
      }
    }
  }
  if (found) *t_out = best;
  return found;
}

}  // namespace

void WorldOptions::Validate() const {
  auto fail = [](const char* field, double value, const char* constraint) {
    ThrowViolated("WorldOptions", field, value, constraint);
  };
  if (!(time_step_sec > 0) || !std::isfinite(time_step_sec)) {
    fail("time_step_sec", time_step_sec, "time_step_sec > 0");
  }
  if (!gravity_W.allFinite()) fail("gravity_W.norm()", gravity_W.norm(), "finite");
  if (!(gaze_ray_length > 0)) fail("gaze_ray_length", gaze_ray_length, "gaze_ray_length > 0");
  if (!(friction >= 0)) fail("friction", friction, "friction >= 0");
  if (!(rest_linear_speed > 0))
    fail("rest_linear_speed", rest_linear_speed, "rest_linear_speed > 0");
  if (!(rest_angular_speed > 0)) {
    fail("rest_angular_speed", rest_angular_speed, "rest_angular_speed > 0");
  }
  if (!(sleep_after_rest_sec >= 0) || !std::isfinite(sleep_after_rest_sec)) {
    fail("sleep_after_rest_sec", sleep_after_rest_sec, "sleep_after_rest_sec >= 0");
  }
}

struct World::Impl {
  // A scene body: one collision object with a compound of its shapes (body frame = object frame).
  struct Body {
    std::unique_ptr<btCollisionObject> object;  // btRigidBody for goals
    btRigidBody* rigid = nullptr;               // non-null for goals
    btScalar mass = 0;
    btVector3 inertia{0, 0, 0};
    bool held = false;
    int rest_steps = 0;  // consecutive steps below the rest thresholds since the release
    Eigen::Vector3d p_BC = Eigen::Vector3d::Zero();         // centre of the shapes' bounding box
    Eigen::Vector3d half_extent = Eigen::Vector3d::Zero();  // of that box, body frame
  };
  struct Link {
    int joint = 0;
    std::unique_ptr<btRigidBody> object;
    std::string name;  // "human/<joint>"
    // The link's contacts with the furniture at pose `contacts_at` (HumanFurnitureContacts):
    // the furniture stands still, so they hold until the link moves or furniture is moved.
    mutable bool contacts_known = false;
    mutable btTransform contacts_at;
    mutable std::vector<Contact> contacts;
  };

  // Closest hit over the objects whose AABB the ray crosses (Bullet's broadphase), intersected
  // exactly with their primitives; the human is transparent when skip_human.
  struct RayCallback : btBroadphaseRayCallback {
    RayCallback(const World::Impl& impl, const Eigen::Vector3d& p_W, const Eigen::Vector3d& v_W,
                double length, bool skip_human)
        : impl_(impl), p_W_(p_W), v_W_(v_W), best_t_(length), skip_human_(skip_human) {
      const btVector3 dir = ToBt(v_W);
      m_rayDirectionInverse.setValue(dir.x() == 0 ? BT_LARGE_FLOAT : 1 / dir.x(),
                                     dir.y() == 0 ? BT_LARGE_FLOAT : 1 / dir.y(),
                                     dir.z() == 0 ? BT_LARGE_FLOAT : 1 / dir.z());
      m_signs[0] = m_rayDirectionInverse[0] < 0.0;
      m_signs[1] = m_rayDirectionInverse[1] < 0.0;
      m_signs[2] = m_rayDirectionInverse[2] < 0.0;
      m_lambda_max = static_cast<btScalar>(length);
    }
    bool process(const btBroadphaseProxy* proxy) override {
      const auto* object = static_cast<const btCollisionObject*>(proxy->m_clientObject);
      const int code = object->getUserIndex();
      if (code < 0 && skip_human_) return true;
      const std::vector<Primitive>& prims =
          code >= 0 ? impl_.body_prims[code] : impl_.link_prims[-1 - code];
      const Eigen::Isometry3d X_WO = ToEigen(object->getWorldTransform());
      for (const Primitive& s : prims) {
        const Eigen::Isometry3d X_WS = X_WO * s.X_OS;
        const Eigen::Vector3d p = X_WS.inverse() * p_W_;
        const Eigen::Vector3d v = X_WS.linear().transpose() * v_W_;
        double t;
        Eigen::Vector3d n;
        if (RayEntry(s, p, v, best_t_, &t, &n)) {
          best_t_ = t;
          normal_W_ = X_WS.linear() * n;
          code_ = code;
          hit_ = true;
        }
      }
      return true;
    }
    const World::Impl& impl_;
    Eigen::Vector3d p_W_, v_W_;  // origin and unit direction
    double best_t_;
    bool skip_human_;
    bool hit_ = false;
    int code_ = 0;
    Eigen::Vector3d normal_W_ = Eigen::Vector3d::UnitZ();
  };

  // Collects the deepest contact per scene body of one human link.
  struct ContactCallback : btCollisionWorld::ContactResultCallback {
    ContactCallback(const World::Impl& impl, int joint, bool goals, std::vector<Contact>* out)
        : impl_(impl), joint_(joint), goals_(goals), out_(out) {}
    bool needsCollision(btBroadphaseProxy* proxy) const override {
      const auto* object = static_cast<const btCollisionObject*>(proxy->m_clientObject);
      const int code = object->getUserIndex();
      if (code < 0) return false;
      const bool is_goal = impl_.scene.body(code).kind == SceneBodyKind::kGoal;
      return is_goal == goals_;
    }
    btScalar addSingleResult(btManifoldPoint& cp, const btCollisionObjectWrapper* a, int, int,
                             const btCollisionObjectWrapper* b, int, int) override {
      if (cp.getDistance() > 0) return 0;
      const bool a_is_link = a->getCollisionObject()->getUserIndex() < 0;
      const btCollisionObject* other =
          a_is_link ? b->getCollisionObject() : a->getCollisionObject();
      const int body = other->getUserIndex();
      const btVector3& point = a_is_link ? cp.getPositionWorldOnB() : cp.getPositionWorldOnA();
      const double depth = -cp.getDistance();
      for (size_t i = first_; i < out_->size(); ++i) {
        Contact& c = (*out_)[i];
        if (c.body == body) {
          if (depth > c.penetration) {
            c.penetration = depth;
            c.point_W = ToEigen(point);
          }
          return 0;
        }
      }
      out_->push_back(Contact{body, joint_, ToEigen(point), depth});
      return 0;
    }
    const World::Impl& impl_;
    int joint_;
    bool goals_;
    std::vector<Contact>* out_;
    size_t first_ = 0;
  };

  Impl(const SceneModel& scene_in, const HumanModel& human_in, const WorldOptions& options_in)
      : scene(scene_in), human(human_in), options(options_in) {
    options.Validate();
    InstallBulletAllocator();
    // Bullet's default pools hold 4,096 contact manifolds and collision algorithms, written
    // through when they are built (a few MB per world); a room of furniture, ten goals and 21
    // links needs a few hundred, and a fuller pool falls back to the heap.
    btDefaultCollisionConstructionInfo pools;
    pools.m_defaultMaxPersistentManifoldPoolSize = 512;
    pools.m_defaultMaxCollisionAlgorithmPoolSize = 512;
    config = std::make_unique<btDefaultCollisionConfiguration>(pools);
    dispatcher = std::make_unique<btCollisionDispatcher>(config.get());
    broadphase = std::make_unique<btDbvtBroadphase>();
    solver = std::make_unique<btSequentialImpulseConstraintSolver>();
    world = std::make_unique<btDiscreteDynamicsWorld>(dispatcher.get(), broadphase.get(),
                                                      solver.get(), config.get());
    world->setGravity(ToBt(options.gravity_W));
    BuildSceneBodies();
    BuildHumanLinks();
    left_wrist = human.FindJoint("lWrist").value_or(-1);
    right_wrist = human.FindJoint("rWrist").value_or(-1);
    ResetState();
  }

  // Removing objects one by one scans the whole pair cache per object (and the dynamics world's
  // list of rigid bodies per rigid body): quadratic in the bodies, minutes for 10,000 goals.
  // Instead the pairs go first, each from the back of the cache in O(1); then the world (the
  // first member destroyed), whose destructor destroys its objects' broadphase proxies against
  // an empty cache.
  ~Impl() {
    btOverlappingPairCache* pairs = broadphase->getOverlappingPairCache();
    for (int n = pairs->getNumOverlappingPairs(); n > 0; n = pairs->getNumOverlappingPairs()) {
      btBroadphasePair& last = pairs->getOverlappingPairArray()[n - 1];
      pairs->removeOverlappingPair(last.m_pProxy0, last.m_pProxy1, dispatcher.get());
    }
  }

  btCompoundShape* NewCompound() {
    // No dynamic AABB tree inside compounds: a few children, and rays through a tree allocate.
    auto compound = std::make_unique<btCompoundShape>(/*enableDynamicAabbTree=*/false);
    btCompoundShape* raw = compound.get();
    shapes.push_back(std::move(compound));
    return raw;
  }

  btCollisionShape* NewPrimitive(SceneShape::Type type, const Eigen::Vector3d& size) {
    std::unique_ptr<btConvexInternalShape> shape;
    Eigen::Vector3d half;
    if (type == SceneShape::Type::kBox) {
      half = 0.5 * size;
      shape = std::make_unique<btBoxShape>(ToBt(half));
    } else {
      half = Eigen::Vector3d(size.x(), size.x(), 0.5 * size.y());
      shape = std::make_unique<btCylinderShapeZ>(ToBt(half));
    }
    shape->setMargin(MarginFor(half));
    btCollisionShape* raw = shape.get();
    shapes.push_back(std::move(shape));
    return raw;
  }

  void BuildSceneBodies() {
    bodies.resize(scene.num_bodies());
    body_prims.resize(scene.num_bodies());
    for (int b = 0; b < scene.num_bodies(); ++b) {
      const SceneBody& sb = scene.body(b);
      Body& body = bodies[b];
      btCompoundShape* compound = NewCompound();
      Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e30), hi = Eigen::Vector3d::Constant(-1e30);
      for (const SceneShape& s : sb.shapes) {
        compound->addChildShape(ToBt(s.X_BS), NewPrimitive(s.type, s.size));
        const Eigen::Vector3d h = s.type == SceneShape::Type::kBox
                                      ? Eigen::Vector3d(0.5 * s.size)
                                      : Eigen::Vector3d(s.size.x(), s.size.x(), 0.5 * s.size.y());
        body_prims[b].push_back(Primitive{
            s.type == SceneShape::Type::kBox ? Primitive::Type::kBox : Primitive::Type::kCylinder,
            h, s.X_BS});
        const Eigen::Matrix3d R = s.X_BS.linear();
        const Eigen::Vector3d e = R.cwiseAbs() * h;
        lo = lo.cwiseMin(s.X_BS.translation() - e);
        hi = hi.cwiseMax(s.X_BS.translation() + e);
      }
      body.p_BC = 0.5 * (lo + hi);
      body.half_extent = 0.5 * (hi - lo);
      if (sb.kind == SceneBodyKind::kGoal) {
        body.mass = static_cast<btScalar>(sb.mass);
        compound->calculateLocalInertia(body.mass, body.inertia);
        btRigidBody::btRigidBodyConstructionInfo info(body.mass, nullptr, compound, body.inertia);
        if (scene.num_goals() > kGoalsAddedAtOrigin) info.m_startWorldTransform = ToBt(sb.X_WB);
        info.m_friction = static_cast<btScalar>(options.friction);
        info.m_rollingFriction = 0.0f;
        info.m_restitution = 0.0f;
        auto rigid = std::make_unique<btRigidBody>(info);
        body.rigid = rigid.get();
        body.object = std::move(rigid);
        body.object->setUserIndex(b);
        world->addRigidBody(body.rigid, kGoalGroup, GoalMask());
      } else {
        body.object = std::make_unique<btCollisionObject>();
        body.object->setCollisionShape(compound);
        body.object->setFriction(static_cast<btScalar>(options.friction));
        body.object->setUserIndex(b);
        body.object->setWorldTransform(ToBt(sb.X_WB));
        // Asleep like Bullet's static rigid bodies: pairs of it with sleeping goals are skipped.
        body.object->setActivationState(ISLAND_SLEEPING);
        world->addCollisionObject(body.object.get(), kStaticGroup, kGoalGroup);
      }
    }
  }

  void BuildStaticAabbs() {
    for (Link& link : links) link.contacts_known = false;
    static_aabbs.clear();
    static_body_aabbs.clear();
    for (const Body& body : bodies) {
      if (body.rigid) continue;
      const auto* compound = static_cast<const btCompoundShape*>(body.object->getCollisionShape());
      StaticBody entry;
      entry.first = static_aabbs.size();
      for (int i = 0; i < compound->getNumChildShapes(); ++i) {
        Aabb box;
        compound->getChildShape(i)->getAabb(
            body.object->getWorldTransform() * compound->getChildTransform(i), box.lo, box.hi);
        static_aabbs.push_back(box);
        if (i == 0) entry.all = box;
        entry.all.lo.setMin(box.lo);
        entry.all.hi.setMax(box.hi);
      }
      entry.last = static_aabbs.size();
      if (entry.last > entry.first) static_body_aabbs.push_back(entry);
    }
  }

  bool NearStatic(const btCollisionObject& object) const {
    btVector3 lo, hi;
    object.getCollisionShape()->getAabb(object.getWorldTransform(), lo, hi);
    for (const StaticBody& body : static_body_aabbs) {
      if (!TestAabbAgainstAabb2(lo, hi, body.all.lo, body.all.hi)) continue;
      for (size_t i = body.first; i < body.last; ++i) {
        if (TestAabbAgainstAabb2(lo, hi, static_aabbs[i].lo, static_aabbs[i].hi)) return true;
      }
    }
    return false;
  }

  // The contacts of `link` with the furniture in its current pose (kept until it or the
  // furniture moves).
  const std::vector<Contact>& FurnitureContacts(const Link& link) const;

  bool Slow(const btRigidBody& rigid) const {
    return rigid.getLinearVelocity().length() < options.rest_linear_speed &&
           rigid.getAngularVelocity().length() < options.rest_angular_speed;
  }

  // After a step: released goals slow for sleep_after_rest_sec go to sleep (ISLAND_SLEEPING,
  // zero velocity). Bullet keeps them asleep until an awake body in contact wakes their island.
  void SleepRestingGoals() {
    if (options.sleep_after_rest_sec <= 0) return;
    const double need = options.sleep_after_rest_sec / options.time_step_sec - 1e-9;
    for (Body& body : bodies) {
      if (!body.rigid || body.held || !body.rigid->isActive()) continue;
      body.rest_steps = Slow(*body.rigid) ? body.rest_steps + 1 : 0;
      if (body.rest_steps < need) continue;
      body.rest_steps = 0;
      body.rigid->setActivationState(ISLAND_SLEEPING);
      body.rigid->setLinearVelocity(btVector3(0, 0, 0));
      body.rigid->setAngularVelocity(btVector3(0, 0, 0));
    }
  }

  // A held goal is kinematic: against the furniture (static) no contact could do anything, so
  // it forms no pairs with it and a step does not test them.
  int GoalMask(bool held = false) const {
    return (held ? 0 : kStaticGroup) | kGoalGroup |
           (options.human_pushes_objects ? kHumanGroup : 0);
  }

  void BuildHumanLinks() {
    link_prims.resize(human.num_joints());
    link_names.resize(human.num_joints());
    for (int j = 0; j < human.num_joints(); ++j) {
      const HumanJointSpec& spec = human.joint(j);
      link_names[j] = "human/" + spec.name;
      if (spec.shapes.empty()) continue;
      btCompoundShape* compound = NewCompound();
      for (const LinkShape& s : spec.shapes) {
        btCollisionShape* child = nullptr;
        if (s.type == LinkShape::Type::kSphere) {
          auto sphere = std::make_unique<btSphereShape>(static_cast<btScalar>(s.size.x()));
          child = sphere.get();
          shapes.push_back(std::move(sphere));
        } else {
          child = NewPrimitive(s.type == LinkShape::Type::kBox ? SceneShape::Type::kBox
                                                               : SceneShape::Type::kCylinder,
                               s.size);
        }
        compound->addChildShape(ToBt(s.X_JS), child);
        Primitive prim;
        prim.X_OS = s.X_JS;
        if (s.type == LinkShape::Type::kSphere) {
          prim.type = Primitive::Type::kSphere;
          prim.half = Eigen::Vector3d::Constant(s.size.x());
        } else if (s.type == LinkShape::Type::kBox) {
          prim.type = Primitive::Type::kBox;
          prim.half = 0.5 * s.size;
        } else {
          prim.type = Primitive::Type::kCylinder;
          prim.half = Eigen::Vector3d(s.size.x(), s.size.x(), 0.5 * s.size.y());
        }
        link_prims[j].push_back(prim);
      }
      btRigidBody::btRigidBodyConstructionInfo info(0.0f, nullptr, compound);
      info.m_friction = static_cast<btScalar>(options.friction);
      Link link;
      link.joint = j;
      link.name = link_names[j];
      link.object = std::make_unique<btRigidBody>(info);
      link.object->setCollisionFlags(link.object->getCollisionFlags() |
                                     btCollisionObject::CF_KINEMATIC_OBJECT);
      link.object->setActivationState(DISABLE_DEACTIVATION);
      link.object->setUserIndex(HumanCode(j));
      // Parked far below the floor until the first SetHumanPose.
      link.object->setWorldTransform(
          btTransform(btMatrix3x3::getIdentity(), btVector3(0, 0, -100)));
      world->addRigidBody(link.object.get(), kHumanGroup,
                          options.human_pushes_objects ? kGoalGroup : 0);
      links.push_back(std::move(link));
    }
  }

  void SetGoalMode(Body& body, bool held) {
    if (body.held == held) return;
    world->removeRigidBody(body.rigid);
    if (held) {
      body.rigid->setMassProps(0.0f, btVector3(0, 0, 0));
      body.rigid->setCollisionFlags(body.rigid->getCollisionFlags() |
                                    btCollisionObject::CF_KINEMATIC_OBJECT);
      body.rigid->setActivationState(DISABLE_DEACTIVATION);
    } else {
      body.rigid->setMassProps(body.mass, body.inertia);
      body.rigid->setCollisionFlags(body.rigid->getCollisionFlags() &
                                    ~btCollisionObject::CF_KINEMATIC_OBJECT);
      body.rigid->forceActivationState(ACTIVE_TAG);
      body.rigid->setDeactivationTime(0);
      body.rest_steps = 0;
    }
    body.rigid->updateInertiaTensor();
    body.rigid->setLinearVelocity(btVector3(0, 0, 0));
    body.rigid->setAngularVelocity(btVector3(0, 0, 0));
    body.rigid->clearForces();
    world->addRigidBody(body.rigid, kGoalGroup, GoalMask(held));
    body.held = held;
  }

  void ResetState() {
    for (int b = 0; b < scene.num_bodies(); ++b) {
      Body& body = bodies[b];
      if (body.rigid) SetGoalMode(body, false);
      const btTransform X = ToBt(scene.body(b).X_WB);
      body.object->setWorldTransform(X);
      if (body.rigid) {
        body.rigid->setInterpolationWorldTransform(X);
        body.rigid->setLinearVelocity(btVector3(0, 0, 0));
        body.rigid->setAngularVelocity(btVector3(0, 0, 0));
        body.rigid->clearForces();
        body.rigid->forceActivationState(ACTIVE_TAG);
      }
      world->updateSingleAabb(body.object.get());
    }
    for (Link& link : links) {
      link.object->setWorldTransform(
          btTransform(btMatrix3x3::getIdentity(), btVector3(0, 0, -100)));
      world->updateSingleAabb(link.object.get());
    }
    world->clearForces();
    BuildStaticAabbs();  // the furniture's boxes where it now stands; no link contacts known
    has_human = false;
    steps = 0;
  }

  Body& GoalBody(int b, const char* what) {
    if (b < 0 || b >= scene.num_bodies()) {
      throw std::out_of_range(std::string("World::") + what + ": body " + std::to_string(b) +
                              " out of range [0, " + std::to_string(scene.num_bodies()) + ")");
    }
    if (!bodies[b].rigid) {
      throw std::invalid_argument(std::string("World::") + what + ": body '" + scene.body(b).name +
                                  "' is " + std::string(SceneBodyKindName(scene.body(b).kind)) +
                                  ", not a goal");
    }
    return bodies[b];
  }

  const Body& AnyBody(int b, const char* what) const {
    if (b < 0 || b >= scene.num_bodies()) {
      throw std::out_of_range(std::string("World::") + what + ": body " + std::to_string(b) +
                              " out of range [0, " + std::to_string(scene.num_bodies()) + ")");
    }
    return bodies[b];
  }

  std::optional<RayHit> Cast(const Eigen::Vector3d& p_W, const Eigen::Vector3d& v_W,
                             double max_distance, RayFilter filter) const {
    const double n = v_W.norm();
    if (!(n > 0) || !std::isfinite(n) || !(max_distance > 0) || !p_W.allFinite()) {
      throw std::invalid_argument(
          "World::CastRay: need a finite origin, a non-zero direction and "
          "max_distance > 0; got |v| = " +
          std::to_string(n) + ", max_distance = " + std::to_string(max_distance));
    }
    const Eigen::Vector3d v = v_W / n;
    if (filter != RayFilter::kSceneOnly) UpdateLinkAabbs();
    RayCallback callback(*this, p_W, v, max_distance, filter == RayFilter::kSceneOnly);
    world->getBroadphase()->rayTest(ToBt(p_W), ToBt(Eigen::Vector3d(p_W + v * max_distance)),
                                    callback);
    if (!callback.hit_) return std::nullopt;
    RayHit hit;
    const int code = callback.code_;
    if (code >= 0) {
      hit.body = code;
      hit.name = scene.body(code).name;
    } else {
      hit.human_joint = -1 - code;
      hit.name = link_names[hit.human_joint];
    }
    hit.distance = callback.best_t_;
    hit.point_W = p_W + callback.best_t_ * v;
    hit.normal_W = callback.normal_W_.normalized();
    return hit;
  }

  Eigen::Vector3d Centre(int body) const {
    const btTransform& X = bodies[body].object->getWorldTransform();
    return ToEigen(X * ToBt(bodies[body].p_BC));
  }

  const SceneModel& scene;
  const HumanModel& human;
  WorldOptions options;
  std::unique_ptr<btDefaultCollisionConfiguration> config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<Body> bodies;
  std::vector<Link> links;
  // After the objects it holds, so that it is destroyed before them, also when the constructor
  // throws half-way (out of memory).
  std::unique_ptr<btDiscreteDynamicsWorld> world;
  std::vector<std::vector<Primitive>> body_prims;  // per scene body, for exact ray casts
  // World AABBs (with Bullet's margins) of the static bodies' shapes: a human link whose AABB
  // meets none of them cannot touch the furniture, and its contact test is skipped.
  struct Aabb {
    btVector3 lo, hi;
  };
  std::vector<Aabb> static_aabbs;
  // Per static body: the union of its shapes' AABBs and its range in static_aabbs.
  struct StaticBody {
    Aabb all;
    size_t first = 0, last = 0;
  };
  std::vector<StaticBody> static_body_aabbs;
  // SetHumanPose moves the links; their broadphase entries, which only ray casts and stepping
  // use (contact tests query with the link's own AABB), are updated by the next ray cast or
  // step (stepSimulation updates every active object's AABB).
  mutable bool link_aabbs_stale = false;

  void UpdateLinkAabbs() const {
    if (!link_aabbs_stale) return;
    for (const Link& link : links) world->updateSingleAabb(link.object.get());
    link_aabbs_stale = false;
  }
  std::vector<std::vector<Primitive>> link_prims;  // per joint (empty without shapes)
  std::vector<std::string> link_names;             // "human/<joint>" per joint
  int left_wrist = -1, right_wrist = -1;           // joints of the hand links
  bool has_human = false;
  std::int64_t steps = 0;
};

World::World(const SceneModel& scene, const HumanModel& human, const WorldOptions& options)
    : impl_(std::make_unique<Impl>(scene, human, options)) {}
World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

const SceneModel& World::scene() const { return impl_->scene; }
const HumanModel& World::human_model() const { return impl_->human; }
const WorldOptions& World::options() const { return impl_->options; }

void World::Reset() {
  // A fresh Bullet world: no cached contact impulses survive, so a reset world behaves exactly
  // like a new one.
  impl_ = std::make_unique<Impl>(impl_->scene, impl_->human, impl_->options);
}
double World::time_sec() const {
  return static_cast<double>(impl_->steps) * impl_->options.time_step_sec;
}
std::int64_t World::step_count() const { return impl_->steps; }

void World::SetHumanPose(const HumanPose& pose) {
  for (Impl::Link& link : impl_->links) {
    link.object->setWorldTransform(ToBt(pose.X_WJ[link.joint]));
  }
  impl_->link_aabbs_stale = true;
  impl_->has_human = true;
}

bool World::has_human() const { return impl_->has_human; }

Eigen::Isometry3d World::HumanLinkPose(int joint) const {
  for (const Impl::Link& link : impl_->links) {
    if (link.joint == joint) return ToEigen(link.object->getWorldTransform());
  }
  throw std::out_of_range("World::HumanLinkPose: joint " + std::to_string(joint) +
                          " has no collision shapes (or is out of range)");
}

void World::SetBodyPose(int body, const Eigen::Isometry3d& X_WB) {
  Impl::Body& b = const_cast<Impl::Body&>(impl_->AnyBody(body, "SetBodyPose"));
  const btTransform X = ToBt(X_WB);
  if (b.rigid) {
    impl_->SetGoalMode(b, true);
    b.rigid->setInterpolationWorldTransform(X);
    b.rigid->setLinearVelocity(btVector3(0, 0, 0));
    b.rigid->setAngularVelocity(btVector3(0, 0, 0));
  }
  b.object->setWorldTransform(X);
  impl_->world->updateSingleAabb(b.object.get());
  if (!b.rigid) impl_->BuildStaticAabbs();
}

Eigen::Isometry3d World::BodyPose(int body) const {
  return ToEigen(impl_->AnyBody(body, "BodyPose").object->getWorldTransform());
}

void World::Release(int body) { impl_->SetGoalMode(impl_->GoalBody(body, "Release"), false); }

bool World::IsHeld(int body) const { return impl_->AnyBody(body, "IsHeld").held; }

void World::PlaceAt(int body, int placement) {
  impl_->GoalBody(body, "PlaceAt");
  SetBodyPose(body, impl_->scene.PoseAtPlacement(body, placement));
  Release(body);
}

Eigen::Vector3d World::LinearVelocity(int body) const {
  const Impl::Body& b = impl_->AnyBody(body, "LinearVelocity");
  if (!b.rigid || b.held) return Eigen::Vector3d::Zero();
  return ToEigen(b.rigid->getLinearVelocity());
}

Eigen::Vector3d World::AngularVelocity(int body) const {
  const Impl::Body& b = impl_->AnyBody(body, "AngularVelocity");
  if (!b.rigid || b.held) return Eigen::Vector3d::Zero();
  return ToEigen(b.rigid->getAngularVelocity());
}

bool World::IsAtRest(int body) const {
  const Impl::Body& b = impl_->AnyBody(body, "IsAtRest");
  return !b.rigid || b.held || impl_->Slow(*b.rigid);
}

bool World::IsAsleep(int body) const {
  const Impl::Body& b = impl_->AnyBody(body, "IsAsleep");
  return b.rigid && !b.held && b.rigid->getActivationState() == ISLAND_SLEEPING;
}

void World::Step() {
  const auto dt = static_cast<btScalar>(impl_->options.time_step_sec);
  // maxSubSteps = 0: exactly one internal step of dt (no accumulator, no interpolation). The
  // step updates the AABBs of the links (kinematic, always active) with the others'.
  impl_->world->stepSimulation(dt, 0, dt);
  impl_->link_aabbs_stale = false;
  ++impl_->steps;
  impl_->SleepRestingGoals();
}

void World::Advance(double duration_sec) {
  if (!(duration_sec >= 0)) {
    throw std::invalid_argument("World::Advance: duration_sec = " + std::to_string(duration_sec) +
                                ". Violated constraint: duration_sec >= 0");
  }
  const auto n =
      static_cast<std::int64_t>(std::llround(duration_sec / impl_->options.time_step_sec));
  for (std::int64_t i = 0; i < n; ++i) Step();
}

std::optional<RayHit> World::CastRay(const Eigen::Vector3d& p_W, const Eigen::Vector3d& v_W,
                                     double max_distance, RayFilter filter) const {
  return impl_->Cast(p_W, v_W, max_distance, filter);
}

std::optional<RayHit> World::CastGazeRay(const predictor::GazeRay& gaze) const {
  if (!gaze.valid || !gaze.origin_W.allFinite() || !gaze.direction_W.allFinite() ||
      gaze.direction_W.squaredNorm() == 0) {
    return std::nullopt;
  }
  return impl_->Cast(gaze.origin_W, gaze.direction_W, impl_->options.gaze_ray_length,
                     RayFilter::kSceneOnly);
}

Eigen::Vector3d World::GoalCentre(int goal) const {
  return impl_->Centre(impl_->scene.goal_bodies().at(goal));
}

void World::GoalVisibility(const Eigen::Vector3d& p_WE, std::vector<bool>* visible) const {
  const std::vector<int>& goals = impl_->scene.goal_bodies();
  visible->assign(goals.size(), false);
  for (size_t g = 0; g < goals.size(); ++g) {
    const int body = goals[g];
    const Impl::Body& b = impl_->bodies[body];
    const Eigen::Isometry3d X_WB = ToEigen(b.object->getWorldTransform());
    // Two targets: the centre, and a point 80 % of the way up to the top (thin plates are seen
    // from above, tall objects over an edge).
    const Eigen::Vector3d centre = X_WB * b.p_BC;
    const double top = (X_WB.linear().cwiseAbs() * b.half_extent).z();
    const Eigen::Vector3d targets[2] = {centre, centre + Eigen::Vector3d(0, 0, 0.8 * top)};
    for (const Eigen::Vector3d& target : targets) {
      const Eigen::Vector3d d = target - p_WE;
      const double dist = d.norm();
      if (dist < 1e-9) {
        (*visible)[g] = true;
        break;
      }
      const std::optional<RayHit> hit = impl_->Cast(p_WE, d, dist + 1e-3, RayFilter::kSceneOnly);
      if (!hit || hit->body == body) {
        (*visible)[g] = true;
        break;
      }
    }
  }
}

void World::HandObjectContacts(std::vector<Contact>* contacts) const {
  contacts->clear();
  if (!impl_->has_human) return;
  for (const Impl::Link& link : impl_->links) {
    if (link.joint != impl_->left_wrist && link.joint != impl_->right_wrist) continue;
    Impl::ContactCallback callback(*impl_, link.joint, /*goals=*/true, contacts);
    callback.first_ = contacts->size();
    impl_->world->contactTest(link.object.get(), callback);
  }
}

namespace {
// Whether `joint` is one of `joints` (all are when that is empty).
bool Selected(int joint, std::span<const int> joints) {
  return joints.empty() || std::find(joints.begin(), joints.end(), joint) != joints.end();
}
}  // namespace

const std::vector<Contact>& World::Impl::FurnitureContacts(const Link& link) const {
  const btTransform& X_WL = link.object->getWorldTransform();
  if (!link.contacts_known || !(X_WL == link.contacts_at)) {
    link.contacts.clear();
    if (NearStatic(*link.object)) {
      ContactCallback callback(*this, link.joint, /*goals=*/false, &link.contacts);
      world->contactTest(link.object.get(), callback);
    }
    link.contacts_at = X_WL;
    link.contacts_known = true;
  }
  return link.contacts;
}

void World::HumanFurnitureContacts(std::vector<Contact>* contacts,
                                   std::span<const int> joints) const {
  contacts->clear();
  if (!impl_->has_human) return;
  for (const Impl::Link& link : impl_->links) {
    if (!Selected(link.joint, joints)) continue;
    const std::vector<Contact>& found = impl_->FurnitureContacts(link);
    contacts->insert(contacts->end(), found.begin(), found.end());
  }
}

double World::HumanFurniturePenetration(double enough, std::span<const int> joints) const {
  double worst = 0.0;
  if (!impl_->has_human) return worst;
  for (const Impl::Link& link : impl_->links) {
    if (!Selected(link.joint, joints)) continue;
    for (const Contact& c : impl_->FurnitureContacts(link)) worst = std::max(worst, c.penetration);
    if (worst >= enough) break;
  }
  return worst;
}

}  // namespace intentsim::sim
