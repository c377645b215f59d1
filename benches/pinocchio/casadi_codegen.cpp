// Pinocchio's CasADi route to C, as a Pinocchio user writes it (benches/pinocchio/README.md).
//
// Reads the export of `cargo run --release --example pinocchio_export` (export.hpp builds the
// Pinocchio model from it, as harness.cpp does), casts the model to casadi::SX, runs the
// algorithms of harness.cpp on symbolic inputs and writes the four functions as one C file with
// casadi::CodeGenerator:
//
//   mass_matrix(q) -> M             crba (LOCAL convention), the upper triangle mirrored below
//   jacobian(q) -> J                computeJointJacobians + getJointJacobian(LOCAL_WORLD_ALIGNED),
//                                   or getFrameJacobian at an offset control point; the task rows
//   gravity(q) -> g                 computeGeneralizedGravity
//   inverse_dynamics(q, v, a) -> t  rnea
//
//   casadi_codegen EXPORT.txt OUT_DIR [--cse]
//
// writes OUT_DIR/vj_casadi.c (the functions are named vj_casadi_<kernel>, with CasADi's usual
// companions _work, _incref, ...) and prints the size of each function (SX instructions).
// casadi_harness.cpp checks and times that C once gcc has compiled it. CasADi's defaults
// throughout; --cse sets the functions' `cse` option (common subexpression elimination, off by
// default in CasADi 3.7), to see what it removes.
//
// Exit status: 0 on success, 2 for a bad export file or bad arguments.

#include <pinocchio/autodiff/casadi.hpp>
#include <casadi/config.h>

#include "export.hpp"

#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/rnea.hpp>

using SX = casadi::SX;
using ModelSX = pin::ModelTpl<SX>;
using DataSX = pin::DataTpl<SX>;
using VectorSX = Eigen::Matrix<SX, Eigen::Dynamic, 1>;
using MatrixSX = Eigen::Matrix<SX, Eigen::Dynamic, Eigen::Dynamic>;

// A symbolic vector: the CasADi symbol (the function's input) and its entries as Eigen sees them.
struct SymbolicVector {
  SX sym;
  VectorSX entries;
  SymbolicVector(const std::string &name, long n) : sym(SX::sym(name, n)), entries(n) {
    for (long i = 0; i < n; ++i) entries[i] = sym(i);
  }
};

template <class Derived>
static SX to_casadi(const Eigen::MatrixBase<Derived> &m) {
  SX out = SX::zeros(m.rows(), m.cols());
  for (long i = 0; i < m.rows(); ++i)
    for (long j = 0; j < m.cols(); ++j) out(i, j) = m(i, j);
  return out;
}

static std::vector<casadi::Function> symbolic_kernels(const Export &ex, const casadi::Dict &opts) {
  const ModelSX model = ex.model.cast<SX>();
  const long n = model.nv;
  const SymbolicVector q("q", n), v("v", n), a("a", n);
  std::vector<casadi::Function> out;

  DataSX d_mass(model);
  pin::crba(model, d_mass, q.entries);
  MatrixSX mass = d_mass.M;
  mass.triangularView<Eigen::StrictlyLower>() = mass.transpose().triangularView<Eigen::StrictlyLower>();
  out.emplace_back("vj_casadi_mass_matrix", std::vector<SX>{q.sym}, std::vector<SX>{to_casadi(mass)}, opts);

  DataSX d_jac(model);
  Eigen::Matrix<SX, 6, Eigen::Dynamic> j6 = Eigen::Matrix<SX, 6, Eigen::Dynamic>::Zero(6, n);
  pin::computeJointJacobians(model, d_jac, q.entries);
  if (ex.cp_at_joint_origin)
    pin::getJointJacobian(model, d_jac, ex.cp_joint, pin::LOCAL_WORLD_ALIGNED, j6);
  else
    pin::getFrameJacobian(model, d_jac, ex.cp_joint, ex.cp_placement.cast<SX>(), pin::LOCAL_WORLD_ALIGNED, j6);
  MatrixSX jt(static_cast<long>(ex.task_rows.size()), n);
  for (long r = 0; r < jt.rows(); ++r) jt.row(r) = j6.row(ex.task_rows[r]);
  out.emplace_back("vj_casadi_jacobian", std::vector<SX>{q.sym}, std::vector<SX>{to_casadi(jt)}, opts);

  DataSX d_grav(model);
  pin::computeGeneralizedGravity(model, d_grav, q.entries);
  out.emplace_back("vj_casadi_gravity", std::vector<SX>{q.sym}, std::vector<SX>{to_casadi(d_grav.g)}, opts);

  DataSX d_id(model);
  pin::rnea(model, d_id, q.entries, v.entries, a.entries);
  out.emplace_back("vj_casadi_inverse_dynamics", std::vector<SX>{q.sym, v.sym, a.sym},
                   std::vector<SX>{to_casadi(d_id.tau)}, opts);
  return out;
}

int main(int argc, char **argv) {
  const bool cse = argc == 4 && std::string(argv[3]) == "--cse";
  if (argc != 3 && !cse) {
    std::cerr << "usage: casadi_codegen EXPORT.txt OUT_DIR [--cse]\n";
    return 2;
  }
  casadi::Dict function_options;
  if (cse) function_options["cse"] = true;
  const Export ex = read_export(argv[1]);
  const std::string dir = std::string(argv[2]) + "/";
  // CasADi's defaults, but the integer type spelled out: casadi_harness.cpp declares the
  // functions with it.
  casadi::CodeGenerator gen("vj_casadi.c", casadi::Dict{{"casadi_int", "long long int"}});
  for (const casadi::Function &f : symbolic_kernels(ex, function_options)) {
    std::printf("casadi %s: %lld SX instructions, %lld nodes\n", f.name().c_str(),
                static_cast<long long>(f.n_instructions()), static_cast<long long>(f.n_nodes()));
    gen.add(f);
  }
  gen.generate(dir);
  std::printf("model %s: CasADi %s%s, written %svj_casadi.c\n", ex.name.c_str(), CASADI_VERSION_STRING,
              cse ? " (cse)" : "", dir.c_str());
  return 0;
}
