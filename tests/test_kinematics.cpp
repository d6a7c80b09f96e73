// Forward kinematics: hand-computed chains, position channels replacing OFFSET per axis, the templated
// and the fast paths agreeing, and ceres::Jet derivatives against finite differences.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <random>

#include "vtmotion/bvh.hpp"
#include "vtmotion/kinematics.hpp"

namespace vtmotion {
namespace {

using C = Channel;

Joint make_joint(std::string name, int parent, Eigen::Vector3d offset, std::vector<Channel> channels,
                 std::vector<Eigen::Vector3d> ends = {}) {
  Joint j;
  j.name = std::move(name);
  j.parent = parent;
  j.offset = offset;
  j.channels = std::move(channels);
  j.end_sites = std::move(ends);
  return j;
}

// hips (6 channels, OFFSET 1 2 3) -> knee (XYZ) -> foot (YXZ) -> End Site (0 0 2).
Skeleton three_joint_chain() {
  std::vector<Joint> j;
  j.push_back(make_joint("hips", -1, {1, 2, 3}, {C::Xposition, C::Yposition, C::Zposition, C::Zrotation, C::Xrotation, C::Yrotation}));
  j.push_back(make_joint("knee", 0, {1, 0, 0}, {C::Xrotation, C::Yrotation, C::Zrotation}));
  j.push_back(make_joint("foot", 1, {0, 1, 0}, {C::Yrotation, C::Xrotation, C::Zrotation}, {{0, 0, 2}}));
  return Skeleton(std::move(j));
}

void expect_vec(const Eigen::Vector3d& got, const Eigen::Vector3d& want, double tol, const std::string& what) {
  EXPECT_LE((got - want).cwiseAbs().maxCoeff(), tol) << what << ": got " << got.transpose() << " want " << want.transpose();
}

TEST(Kinematics, ThreeJointChainByHand) {
  const Skeleton sk = three_joint_chain();
  ASSERT_EQ(sk.channel_count(), 12);
  // hips at (10, 20, 30) (position channels replace OFFSET), Rz(90);
  // knee = hips + Rz90 * (1 0 0) = (10, 21, 30), W = Rz90 Rx90 = [0 0 1; 1 0 0; 0 1 0];
  // foot = knee + W * (0 1 0) = (10, 21, 31), W' = W Ry90 = [-1 0 0; 0 0 1; 0 1 0];
  // end  = foot + W' * (0 0 2) = (10, 23, 31).
  const double row[12] = {10, 20, 30, 90, 0, 0, 90, 0, 0, 90, 0, 0};
  KinematicsWorkspace<double> fast, templ;
  forward_kinematics_fast(sk, row, fast);
  forward_kinematics<double>(sk, row, templ);
  for (auto* ws : {&fast, &templ}) {
    expect_vec(ws->world_position[0], {10, 20, 30}, 1e-14, "hips");
    expect_vec(ws->world_position[1], {10, 21, 30}, 1e-14, "knee");
    expect_vec(ws->world_position[2], {10, 21, 31}, 1e-14, "foot");
    Eigen::Matrix3d w2;
    w2 << -1, 0, 0, 0, 0, 1, 0, 1, 0;
    EXPECT_LT((ws->world_from_joint_rotation[2] - w2).cwiseAbs().maxCoeff(), 1e-15);
    std::vector<Eigen::Vector3d> ends;
    end_site_positions(sk, *ws, ends);
    ASSERT_EQ(ends.size(), 1u);
    expect_vec(ends[0], {10, 23, 31}, 1e-14, "end site");
  }
  // All channels zero: the root's position channels (0 0 0) replace its OFFSET.
  const double zero[12] = {};
  forward_kinematics_fast(sk, zero, fast);
  expect_vec(fast.world_position[0], {0, 0, 0}, 0, "hips at rest channels");
  expect_vec(fast.world_position[2], {1, 1, 0}, 0, "foot at rest channels");
  // Skeleton::rest_positions uses offsets only (the root at its OFFSET).
  const auto rest = sk.rest_positions();
  expect_vec(rest[2], {2, 3, 3}, 0, "rest foot");
  EXPECT_DOUBLE_EQ(sk.rest_height(), 2.0);  // extent along Z: root z 3 .. end site z 5
}

TEST(Kinematics, PlanarArmAt30And60Degrees) {
  std::vector<Joint> j;
  j.push_back(make_joint("shoulder", -1, {0, 0, 0}, {C::Zrotation}));
  j.push_back(make_joint("elbow", 0, {2, 0, 0}, {C::Zrotation}));
  j.push_back(make_joint("wrist", 1, {1, 0, 0}, {}, {{0.5, 0, 0}}));
  const Skeleton sk(std::move(j));
  const double row[2] = {30, 60};
  KinematicsWorkspace<double> ws;
  forward_kinematics_fast(sk, row, ws);
  // elbow = 2 (cos 30, sin 30) = (sqrt 3, 1); wrist = elbow + (cos 90, sin 90) = (sqrt 3, 2).
  expect_vec(ws.world_position[1], {std::sqrt(3.0), 1, 0}, 1e-15, "elbow");
  expect_vec(ws.world_position[2], {std::sqrt(3.0), 2, 0}, 1e-15, "wrist");
  std::vector<Eigen::Vector3d> ends;
  end_site_positions(sk, ws, ends);
  expect_vec(ends[0], {std::sqrt(3.0), 2.5, 0}, 1e-15, "end site");
}

TEST(Kinematics, PositionChannelsReplaceOffsetPerAxis) {
  std::vector<Joint> j;
  // Mixamo-like root: OFFSET 5 201 7 and only a Y position channel.
  j.push_back(make_joint("root", -1, {5, 201, 7}, {C::Yposition}));
  // A child with X and Z position channels: Y stays the OFFSET's.
  j.push_back(make_joint("child", 0, {1, 2, 9}, {C::Zposition, C::Xposition}));
  j.push_back(make_joint("leaf", 1, {0, 0, 1}, {}));
  const Skeleton sk(std::move(j));
  const double row[3] = {100, 4, 3};  // root Y = 100; child Z = 4, X = 3
  KinematicsWorkspace<double> fast, templ;
  forward_kinematics_fast(sk, row, fast);
  forward_kinematics<double>(sk, row, templ);
  for (auto* ws : {&fast, &templ}) {
    expect_vec(ws->world_position[0], {5, 100, 7}, 0, "root (replace, not 201 + 100)");
    expect_vec(ws->world_position[1], {8, 102, 11}, 0, "child = root + (3, 2, 4)");
    expect_vec(ws->world_position[2], {8, 102, 12}, 0, "leaf");
  }
  EXPECT_EQ(local_translation(sk.joint(1), sk.layout(1), row), Eigen::Vector3d(3, 2, 4));
}

TEST(Kinematics, PositionChannelsReplaceInParsedFile) {
  // Same through the reader, with a rotated parent: the replaced translation is in the parent frame.
  const auto m = parse_bvh(
      "HIERARCHY\nROOT r\n{\n\tOFFSET 0 200 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
      "\tJOINT c\n\t{\n\t\tOFFSET 7 7 7\n\t\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
      "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 1 0\n\t\t}\n\t}\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n"
      "1 2 3 90 0 0 4 0 0 0 0 0\n",
      "replace.bvh");
  KinematicsWorkspace<double> ws;
  forward_kinematics_fast(m.skeleton, m.motion.frame(0).data(), ws);
  expect_vec(ws.world_position[0], {1, 2, 3}, 1e-14, "root");
  expect_vec(ws.world_position[1], {1, 6, 3}, 1e-14, "child = root + Rz90 (4 0 0)");
  std::vector<Eigen::Vector3d> ends;
  end_site_positions(m.skeleton, ws, ends);
  expect_vec(ends[0], {0, 6, 3}, 1e-14, "end = child + Rz90 (0 1 0)");
}

// A skeleton with every kind of channel layout: 6, 3 in several orders, 0, 1 and 2 rotations,
// partial position channels, two End Sites on one joint.
Skeleton mixed_skeleton() {
  std::vector<Joint> j;
  j.push_back(make_joint("root", -1, {0.5, 90, -3}, {C::Xposition, C::Yposition, C::Zposition, C::Zrotation, C::Xrotation, C::Yrotation}));
  j.push_back(make_joint("spine", 0, {0, 10, 0}, {C::Zrotation, C::Yrotation, C::Xrotation}));
  j.push_back(make_joint("chest", 1, {0, 12, 1}, {C::Xrotation, C::Zrotation, C::Yrotation}));
  j.push_back(make_joint("neck", 2, {0, 8, 0}, {}, {{0, 3, 0}}));
  j.push_back(make_joint("arm", 2, {-6, 6, 0}, {C::Yrotation, C::Zrotation, C::Xrotation, C::Xposition}));
  j.push_back(make_joint("forearm", 4, {-11, 0, 0.5}, {C::Yrotation}));
  j.push_back(make_joint("hand", 5, {-9, 0, 0}, {C::Zrotation, C::Xrotation}, {{-4, 0, 0}, {-2, 0, 2}}));
  j.push_back(make_joint("leg", 0, {4, -2, 0}, {C::Yposition, C::Zposition, C::Xposition, C::Yrotation, C::Xrotation, C::Zrotation}));
  j.push_back(make_joint("shin", 7, {0, -40, 0}, {C::Zrotation, C::Xrotation, C::Yrotation}, {{0, -42, 3}}));
  return Skeleton(std::move(j));
}

TEST(Kinematics, TemplatedEqualsFast) {
  const Skeleton sk = mixed_skeleton();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-400, 400), pos(-50, 50);
  std::vector<double> row(sk.channel_count());
  KinematicsWorkspace<double> fast, templ;
  for (int n = 0; n < 500; ++n) {
    for (int i = 0; i < sk.joint_count(); ++i) {
      const Joint& j = sk.joint(i);
      for (size_t k = 0; k < j.channels.size(); ++k)
        row[j.first_channel + k] = is_rotation(j.channels[k]) ? angle(rng) : pos(rng);
    }
    if (n % 7 == 0) row[4] = 0.0;  // the fast path skips zero angles
    forward_kinematics_fast(sk, row.data(), fast);
    forward_kinematics<double>(sk, row.data(), templ);
    for (int i = 0; i < sk.joint_count(); ++i) {
      ASSERT_LT((fast.world_position[i] - templ.world_position[i]).norm(), 1e-11) << sk.joint(i).name;
      ASSERT_LT((fast.world_from_joint_rotation[i] - templ.world_from_joint_rotation[i]).cwiseAbs().maxCoeff(), 1e-13);
    }
    // Independent composition with Eigen's AngleAxis: W_j = W_parent * T(t_j) * R_j.
    std::vector<Eigen::Isometry3d> w(sk.joint_count());
    for (int i = 0; i < sk.joint_count(); ++i) {
      const Joint& j = sk.joint(i);
      Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
      Eigen::Vector3d t = j.offset;
      Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
      for (size_t k = 0; k < j.channels.size(); ++k) {
        const double v = row[j.first_channel + k];
        if (is_rotation(j.channels[k]))
          r = r * Eigen::AngleAxisd(v * M_PI / 180, Eigen::Vector3d::Unit(axis_of(j.channels[k]))).toRotationMatrix();
        else
          t[axis_of(j.channels[k])] = v;
      }
      local.translation() = t;
      local.linear() = r;
      w[i] = j.parent < 0 ? local : w[j.parent] * local;
      ASSERT_LT((w[i].translation() - fast.world_position[i]).norm(), 1e-11) << j.name;
    }
  }
}

TEST(Kinematics, WorldPositionsThreadsAndRanges) {
  const Skeleton sk = mixed_skeleton();
  Motion m;
  m.frame_count = 1000;
  m.channel_count = sk.channel_count();
  m.values.resize(static_cast<size_t>(m.frame_count) * m.channel_count);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-90, 90);
  for (double& v : m.values) v = u(rng);
  const int n = sk.joint_count();
  const auto all1 = world_positions(sk, m, {}, 1);
  const auto all2 = world_positions(sk, m, {}, 2);
  ASSERT_EQ(all1.size(), static_cast<size_t>(1000 * n));
  ASSERT_EQ(all1, all2);
  KinematicsWorkspace<double> ws;
  for (int f : {0, 1, 517, 999}) {
    forward_kinematics_fast(sk, m.frame(f).data(), ws);
    for (int i = 0; i < n; ++i) EXPECT_EQ(all1[static_cast<size_t>(f) * n + i], ws.world_position[i]);
  }
  const auto part = world_positions(sk, m, FrameRange{10, 21, 5}, 2);  // frames 10, 15, 20
  ASSERT_EQ(part.size(), static_cast<size_t>(3 * n));
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < n; ++i) EXPECT_EQ(part[static_cast<size_t>(k) * n + i], all1[static_cast<size_t>(10 + 5 * k) * n + i]);
  EXPECT_THROW(world_positions(sk, m, FrameRange{0, 1001, 1}), Error);
  EXPECT_THROW(world_positions(sk, m, FrameRange{5, 5, 1}), Error);
}

TEST(Kinematics, JetDerivativeMatchesFiniteDifference) {
  using J = ceres::Jet<double, 3>;
  const Skeleton sk = mixed_skeleton();
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-80, 80);
  std::vector<double> row(sk.channel_count());
  for (double& v : row) v = u(rng);
  // Differentiate with respect to: the root's Zrotation, the chest's first rotation, the arm's Xposition.
  const int wrt[3] = {sk.joint(0).first_channel + 3, sk.joint(2).first_channel, sk.joint(4).first_channel + 3};
  std::vector<J> jrow(row.size());
  for (size_t c = 0; c < row.size(); ++c) jrow[c] = J(row[c]);
  for (int d = 0; d < 3; ++d) jrow[wrt[d]].v[d] = 1.0;
  KinematicsWorkspace<J> jws;
  forward_kinematics<J>(sk, jrow.data(), jws);
  KinematicsWorkspace<double> ws;
  forward_kinematics_fast(sk, row.data(), ws);
  const int hand = *sk.find("hand");
  for (int i = 0; i < sk.joint_count(); ++i)
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(jws.world_position[i][a].a, ws.world_position[i][a], 1e-11);
  double largest = 0;
  for (int d = 0; d < 3; ++d) {
    const double h = 1e-5;
    std::vector<double> plus = row, minus = row;
    plus[wrt[d]] += h;
    minus[wrt[d]] -= h;
    KinematicsWorkspace<double> wp, wm;
    forward_kinematics_fast(sk, plus.data(), wp);
    forward_kinematics_fast(sk, minus.data(), wm);
    for (int i = 0; i < sk.joint_count(); ++i) {
      const Eigen::Vector3d fd = (wp.world_position[i] - wm.world_position[i]) / (2 * h);
      for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR(jws.world_position[i][a].v[d], fd[a], 1e-6 * (1 + std::abs(fd[a])))
            << sk.joint(i).name << " axis " << a << " wrt " << d;
        if (i == hand) largest = std::max(largest, std::abs(fd[a]));
      }
    }
  }
  EXPECT_GT(largest, 0.1);  // the derivatives are not trivially zero
  // Joints before the arm do not depend on the arm's position channel.
  EXPECT_EQ(jws.world_position[*sk.find("neck")][0].v[2], 0.0);
}

TEST(Kinematics, SkeletonValidation) {
  std::vector<Joint> bad;
  bad.push_back(make_joint("a", -1, {0, 0, 0}, {}));
  bad.push_back(make_joint("a", 0, {0, 0, 0}, {}));
  EXPECT_THROW(Skeleton{bad}, Error);
  bad[1].name = "b";
  bad[1].parent = 1;
  EXPECT_THROW(Skeleton{bad}, Error);
  bad[1].parent = 0;
  bad[1].offset.x() = std::nan("");
  EXPECT_THROW(Skeleton{bad}, Error);
  bad[1].offset.x() = 0;
  bad[1].channels = {C::Xrotation, C::Xrotation};
  EXPECT_THROW(Skeleton{bad}, Error);
  bad[1].channels = {C::Xrotation, C::Zposition};
  const Skeleton ok(bad);
  EXPECT_EQ(ok.channel_count(), 2);
  EXPECT_EQ(ok.joint(1).first_channel, 0);
  EXPECT_EQ(ok.layout(1).position_channel[2], 1);
  EXPECT_FALSE(ok.rotation_order(1));
  EXPECT_EQ(*ok.find("b"), 1);
  EXPECT_FALSE(ok.find("c"));
  // Not depth-first: c (child of a) after b's child d would be fine, but d after c under b is not.
  std::vector<Joint> order;
  order.push_back(make_joint("a", -1, {0, 0, 0}, {}));
  order.push_back(make_joint("b", 0, {0, 0, 0}, {}));
  order.push_back(make_joint("c", 0, {0, 0, 0}, {}));
  order.push_back(make_joint("d", 1, {0, 0, 0}, {}));
  EXPECT_THROW(Skeleton{order}, Error);
}

}  // namespace
}  // namespace vtmotion
