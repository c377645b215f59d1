// Pinocchio side of the vjoint benchmarks (benches/pinocchio/README.md).
//
// Reads the export that `cargo run --release --example pinocchio_export` writes (the model of one
// spec without virtual joints, the benchmark configurations and vjoint's results at each), builds
// the same model with Pinocchio's addJoint / appendBodyToJoint, checks that every Pinocchio result
// equals vjoint's (relative 1e-9, scale max(1, max |vjoint|), as the criterion bench checks its
// kernels), and only then times each algorithm: median ns per call over 50 samples, each sample
// walking through the configurations one per call (as criterion does on the Rust side).
//
//   harness EXPORT.txt [--check-only] [--samples S]
//
// Exit status: 0 on success, 1 when a result disagrees (the table is then not written), 2 for a
// bad export file or bad arguments.

#include "export.hpp"

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/compute-all-terms.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

using Matrix6x = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

// ------------------------------------------------------------------------------------------------
// The kernels, written as a Pinocchio user writes them. Each returns what it computed (a reference
// into `data` or a small result), so the check reads exactly what the timing runs.

static void symmetrize_upper(MatrixXd &m) {
  m.triangularView<Eigen::StrictlyLower>() = m.transpose().triangularView<Eigen::StrictlyLower>();
}
static void symmetrize_upper(pin::Data::RowMatrixXs &m) {
  m.triangularView<Eigen::StrictlyLower>() = m.transpose().triangularView<Eigen::StrictlyLower>();
}

struct Bench {
  const Export &ex;
  pin::Data data;
  Matrix6x J6;
  VectorXd zero;
  VectorXd osc_tau;
  explicit Bench(const Export &e)
      : ex(e), data(e.model), J6(Matrix6x::Zero(6, e.model.nv)), zero(VectorXd::Zero(e.model.nv)),
        osc_tau(e.model.nv) {}

  // crba (LOCAL convention, the default); the upper triangle is what Pinocchio fills.
  void crba(const Config &c) { pin::crba(ex.model, data, c.q); }
  // computeJointJacobians + getJointJacobian (or getFrameJacobian at an offset control point),
  // in base-aligned axes at the control point: vjoint's Jacobian.
  void jacobian(const Config &c) {
    pin::computeJointJacobians(ex.model, data, c.q);
    if (ex.cp_at_joint_origin)
      pin::getJointJacobian(ex.model, data, ex.cp_joint, pin::LOCAL_WORLD_ALIGNED, J6);
    else
      pin::getFrameJacobian(ex.model, data, ex.cp_joint, ex.cp_placement, pin::LOCAL_WORLD_ALIGNED, J6);
  }
  void gravity(const Config &c) { pin::computeGeneralizedGravity(ex.model, data, c.q); }
  void rnea(const Config &c) { pin::rnea(ex.model, data, c.q, c.v, c.a); }
  void aba(const Config &c) { pin::aba(ex.model, data, c.q, c.v, c.tau); }
  void minv(const Config &c) { pin::computeMinverse(ex.model, data, c.q); }

  // The plain operational-space step (Khatib), as vjoint's PlainOsc computes it with full
  // compensation and a held target: tau = J^T Lambda (kp e - kv J qd - Jdot qd) + b + g,
  // e = [p_d - p; log3(R_d R^T)], Lambda = (J M^-1 J^T)^-1.
  void osc(const Config &c) {
    const pin::Model &model = ex.model;
    // Jdot qd: second-order forward kinematics at zero acceleration, the classical acceleration
    // of the control point (Pinocchio's documented route).
    pin::forwardKinematics(model, data, c.q, c.v, zero);
    const pin::Motion jdq =
        pin::getFrameClassicalAcceleration(model, data, ex.cp_joint, ex.cp_placement, pin::LOCAL_WORLD_ALIGNED);
    // M, b + g (nle), the joint Jacobians and the placements in one pass.
    pin::computeAllTerms(model, data, c.q, c.v);
    pin::getFrameJacobian(model, data, ex.cp_joint, ex.cp_placement, pin::LOCAL_WORLD_ALIGNED, J6);
    const pin::SE3 oMf = data.oMi[ex.cp_joint] * ex.cp_placement;
    // M^-1 (Pinocchio's ABA-based inverse; the upper triangle).
    pin::computeMinverse(model, data, c.q);
    symmetrize_upper(data.Minv);
    const Matrix6 a = J6 * data.Minv * J6.transpose();
    const Eigen::LLT<Matrix6> llt(a);
    Vector6 e;
    e.head<3>() = c.target.translation() - oMf.translation();
    e.tail<3>() = pin::log3(Eigen::Matrix3d(c.target.rotation() * oMf.rotation().transpose()));
    const Vector6 xd = J6 * c.v;
    const Vector6 fstar = ex.kp * e - ex.kv * xd - jdq.toVector();
    osc_tau.noalias() = J6.transpose() * llt.solve(fstar);
    osc_tau += data.nle;
  }
};

// ------------------------------------------------------------------------------------------------
// The check.

static bool check(Bench &b, double tol) {
  const Export &ex = b.ex;
  const long m = static_cast<long>(ex.task_rows.size());
  std::vector<Worst> worst = {{"crba"}, {"jacobian"}, {"gravity"}, {"rnea"}, {"aba"}, {"computeMinverse"}, {"osc_step"}};
  // The worst error per kernel; a NaN error sticks (and fails).
  auto note = [&](size_t k, double e, long c) {
    if (std::isnan(worst[k].err)) return;
    if (worst[k].at < 0 || !(e <= worst[k].err)) {
      worst[k].err = e;
      worst[k].at = c;
    }
  };
  // The OSC step solves with A = J M^-1 J^T: where A is ill-conditioned, rounding alone moves
  // the torque by about cond(A) * eps relative in any implementation (vjoint's generated and
  // reference steps differ by as much there). So its bound is max(tol, 100 eps cond(A)): the
  // tolerance wherever cond(A) <= 4.5e4 (the median configuration here: 1.9e3).
  double osc_cond_max = 0;
  long osc_widened = 0;
  for (long c = 0; c < static_cast<long>(ex.cfg.size()); ++c) {
    const Config &cf = ex.cfg[c];
    const Expected &w = ex.want[c];
    b.crba(cf);
    MatrixXd mass = b.data.M;
    symmetrize_upper(mass);
    note(0, rel_err(mass, w.mass), c);
    b.jacobian(cf);
    MatrixXd jt(m, ex.model.nv);
    for (long r = 0; r < m; ++r) jt.row(r) = b.J6.row(ex.task_rows[r]);
    note(1, rel_err(jt, w.jacobian), c);
    b.gravity(cf);
    note(2, rel_err(b.data.g, w.gravity), c);
    b.rnea(cf);
    note(3, rel_err(b.data.tau, w.rnea), c);
    b.aba(cf);
    note(4, rel_err(b.data.ddq, w.aba), c);
    b.minv(cf);
    MatrixXd minv = b.data.Minv;
    symmetrize_upper(minv);
    note(5, rel_err(minv, w.minv), c);
    if (m == 6) {
      b.osc(cf);
      const Matrix6 a = b.J6 * b.data.Minv * b.J6.transpose();
      const Vector6 ev = Eigen::SelfAdjointEigenSolver<Matrix6>(a, Eigen::EigenvaluesOnly).eigenvalues();
      const double cond = ev.maxCoeff() / ev.minCoeff();
      const double bound = std::max(tol, 100.0 * 2.220446049250313e-16 * cond);
      const double e = rel_err(b.osc_tau, w.osc);
      osc_widened += bound > tol;
      osc_cond_max = std::max(osc_cond_max, cond);
      // Recorded as the error scaled to the tolerance: passes iff err <= bound.
      const double scaled = e / bound * tol;
      note(6, e <= tol ? e : scaled, c);
    }
  }
  bool ok = true;
  for (size_t k = 0; k < worst.size(); ++k) {
    if (k == 6 && m != 6) {
      std::printf("check %-16s skipped (the step is written for a 6-row task; this spec has %ld rows)\n",
                  worst[k].kernel.c_str(), m);
      continue;
    }
    const bool good = worst[k].err <= tol;
    ok = ok && good;
    std::printf("check %-16s worst relative error %.1e (configuration %ld) %s\n", worst[k].kernel.c_str(),
                worst[k].err, worst[k].at, good ? "ok" : "DISAGREES");
    if (k == 6)
      std::printf("      (osc_step: error scaled to the bound max(1e-9, 100 eps cond(J M^-1 J^T)); the bound is "
                  "wider than 1e-9 at %ld of %zu configurations, cond up to %.1e)\n",
                  osc_widened, ex.cfg.size(), osc_cond_max);
  }
  return ok;
}

// ------------------------------------------------------------------------------------------------

int main(int argc, char **argv) {
  const Args args = parse_args(argc, argv, "harness");
  const std::string &file = args.file;
  const bool check_only = args.check_only;
  const int samples = args.samples;
  const Export ex = read_export(file);
  Bench b(ex);
  std::printf("model %s: %d joints, %zu configurations, Pinocchio %s, Eigen %d.%d.%d\n", ex.name.c_str(),
              ex.model.nv, ex.cfg.size(), PINOCCHIO_VERSION, EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION,
              EIGEN_MINOR_VERSION);
  if (!check(b, 1e-9)) {
    std::fprintf(stderr, "%s: Pinocchio and vjoint disagree (tolerance 1e-9 relative): not timing\n",
                 file.c_str());
    return 1;
  }
  if (check_only) return 0;
  struct Row {
    const char *kernel;
    std::function<void(const Config &)> call;
  };
  std::vector<Row> rows = {
      {"crba", [&](const Config &c) { b.crba(c); keep(b.data.M(0, 0)); }},
      {"jacobian", [&](const Config &c) { b.jacobian(c); keep(b.J6(0, 0)); }},
      {"gravity", [&](const Config &c) { b.gravity(c); keep(b.data.g[0]); }},
      {"rnea", [&](const Config &c) { b.rnea(c); keep(b.data.tau[0]); }},
      {"aba", [&](const Config &c) { b.aba(c); keep(b.data.ddq[0]); }},
      {"computeMinverse", [&](const Config &c) { b.minv(c); keep(b.data.Minv(0, 0)); }},
  };
  if (ex.task_rows.size() == 6) rows.push_back({"osc_step", [&](const Config &c) { b.osc(c); keep(b.osc_tau[0]); }});
  for (const Row &r : rows) {
    Timing t = time_kernel(ex, samples, r.call);
    std::printf("time %s %.1f %.1f\n", r.kernel, t.median_ns, t.fastest_ns);
    std::fflush(stdout);
  }
  return 0;
}
