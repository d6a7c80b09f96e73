// Outside share and newly outside (DOMAIN.md section 6): the angle pass of `vtmotion check` (model joints
// through canonical names, Table I references, the model's rest calibration, FeasibleRegion's verdict)
// on the output's compared frames and on the source at the same times.
#include <algorithm>
#include <cmath>
#include <optional>

#include "metrics/internal.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/check.hpp"
#include "vtmotion/learn.hpp"
#include "vtmotion/metrics.hpp"
#include "vtmotion/rest_calibration.hpp"
#include "vtmotion/vector_torsion.hpp"

namespace vtmotion::metrics_detail {

namespace {

// A model's joints on one motion, with the calibration the model asks for.
struct AnglePass {
  std::vector<ModelJoint> joints;  // the ones the model has, with the same references
  std::vector<ReferenceJoints> refs;
  std::optional<RestCalibration> calibration;
  std::vector<double> zeta, omega;

  void frame(const Eigen::Vector3d* positions) {
    frame_angles(refs, positions, zeta.data(), omega.data());
    if (calibration)
      for (std::size_t k = 0; k < refs.size(); ++k) calibration->apply(k, zeta[k], omega[k]);
  }
};

// 1 outside, 0 inside, -1 undefined (as check_motion decides).
int verdict(const FeasibleRegion& region, double zeta, double omega) {
  const double d = region.distance_outside_deg(zeta, omega);
  if (std::isnan(d)) return -1;
  return d > 0.0 || !region.contains(zeta, omega) ? 1 : 0;
}

}  // namespace

OutsideFigures outside_figures(const MeasuredMotion& s, const MeasuredMotion& o, const TimeBase& tb,
                               const RegionModel& model, const FeasibleRegions& regions, const std::string& name) {
  OutsideFigures out;
  out.model = name;
  if (!model.calibration.empty() && !is_rest_calibration(model.calibration))
    throw Error("unknown model calibration '" + model.calibration + "'");
  const std::vector<ModelJoint> sj = model_joints_of(s.file.skeleton, s.mapping, model);
  const std::vector<ModelJoint> oj = model_joints_of(o.file.skeleton, o.mapping, model);
  AnglePass ps, po;
  std::vector<const FeasibleRegion*> region_of;
  for (const auto& h : model.joints) {
    const FeasibleRegion* region = regions.find(h.joint);
    auto is = std::find_if(sj.begin(), sj.end(), [&](const ModelJoint& a) { return a.name == h.joint; });
    auto io = std::find_if(oj.begin(), oj.end(), [&](const ModelJoint& a) { return a.name == h.joint; });
    if (!region || is == sj.end() || io == oj.end()) continue;
    ps.joints.push_back(*is);
    po.joints.push_back(*io);
    ps.refs.push_back(is->refs);
    po.refs.push_back(io->refs);
    region_of.push_back(region);
    out.joint_names.push_back(h.joint);
  }
  out.joints = static_cast<int>(region_of.size());
  if (region_of.empty()) return out;
  if (is_rest_calibration(model.calibration)) {
    ps.calibration = rest_calibration(s.file.skeleton, s.mapping, ps.refs, &s.file.motion, model.calibration);
    po.calibration = rest_calibration(o.file.skeleton, o.mapping, po.refs, &o.file.motion, model.calibration);
  }
  const std::size_t m = region_of.size();
  for (AnglePass* p : {&ps, &po}) {
    p->zeta.resize(m);
    p->omega.resize(m);
  }
  std::vector<long long> both(m, 0), out_outside(m, 0), src_outside(m, 0), newly(m, 0);
  std::vector<Eigen::Vector3d> src_positions(s.joint_count());
  for (int i = 0; i < tb.count(); ++i) {
    const int k = tb.first + i;
    for (int j = 0; j < s.joint_count(); ++j) src_positions[j] = position_at(s, tb.samples[i], j);
    ps.frame(src_positions.data());
    po.frame(&o.positions[static_cast<std::size_t>(k) * o.joint_count()]);
    for (std::size_t q = 0; q < m; ++q) {
      const int vs = verdict(*region_of[q], ps.zeta[q], ps.omega[q]);
      const int vo = verdict(*region_of[q], po.zeta[q], po.omega[q]);
      if (vs < 0 || vo < 0) continue;
      ++both[q];
      out_outside[q] += vo;
      src_outside[q] += vs;
      newly[q] += vo == 1 && vs == 0;
    }
  }
  long long tb_all = 0, to = 0, ts = 0, tn = 0;
  for (std::size_t q = 0; q < m; ++q) {
    tb_all += both[q];
    to += out_outside[q];
    ts += src_outside[q];
    tn += newly[q];
    const double d = static_cast<double>(both[q]);
    out.joint_output_share.push_back(both[q] ? out_outside[q] / d : kNotMeasured);
    out.joint_source_share.push_back(both[q] ? src_outside[q] / d : kNotMeasured);
    out.joint_newly_outside_share.push_back(both[q] ? newly[q] / d : kNotMeasured);
  }
  out.joint_frames = tb_all;
  if (tb_all > 0) {
    out.output_share = static_cast<double>(to) / tb_all;
    out.source_share = static_cast<double>(ts) / tb_all;
    out.newly_outside_share = static_cast<double>(tn) / tb_all;
  }
  return out;
}

}  // namespace vtmotion::metrics_detail
