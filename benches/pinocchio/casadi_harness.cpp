// The CasADi-generated C of Pinocchio's algorithms, checked and timed (benches/pinocchio/README.md).
//
// Linked with the C that casadi_codegen writes for one export (vj_casadi.c, compiled by gcc -O3
// -march=native): reads the same export (export.hpp), calls each generated function on every
// configuration and checks it against vjoint's results with harness.cpp's measure (relative 1e-9,
// scale max(1, max |vjoint|)), and only then times each function with harness.cpp's loop: median
// ns per call over 50 samples, each sample walking through the configurations one per call.
//
//   casadi_harness EXPORT.txt [--check-only] [--samples S]
//
// Prints `time casadi:<kernel> MEDIAN FASTEST` lines (kernels named as harness.cpp names them).
// Exit status: 0 on success, 1 when a result disagrees (nothing is timed), 2 for a bad export file
// or bad arguments.

#include "export.hpp"

// CasADi's calling convention for generated functions (casadi_int is set to long long int by
// casadi_codegen.cpp, casadi_real is CasADi's default double).
extern "C" {
typedef long long int casadi_int;
typedef int (*CasadiEval)(const double **arg, double **res, casadi_int *iw, double *w, int mem);
typedef int (*CasadiWork)(casadi_int *sz_arg, casadi_int *sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define VJ_CASADI_DECLARE(k)                                                                  \
  int vj_casadi_##k(const double **arg, double **res, casadi_int *iw, double *w, int mem); \
  int vj_casadi_##k##_work(casadi_int *sz_arg, casadi_int *sz_res, casadi_int *sz_iw, casadi_int *sz_w);
VJ_CASADI_DECLARE(mass_matrix)
VJ_CASADI_DECLARE(jacobian)
VJ_CASADI_DECLARE(gravity)
VJ_CASADI_DECLARE(inverse_dynamics)
}

// One generated function with its work arrays, allocated once; `call` allocates nothing.
struct Generated {
  std::string kernel;
  CasadiEval eval;
  long rows, cols;
  std::vector<const double *> arg;
  std::vector<double *> res;
  std::vector<casadi_int> iw;
  std::vector<double> w, out;
  Generated(std::string k, CasadiEval e, CasadiWork work, long r, long c)
      : kernel(std::move(k)), eval(e), rows(r), cols(c), out(static_cast<size_t>(r * c)) {
    casadi_int n_arg = 0, n_res = 0, n_iw = 0, n_w = 0;
    work(&n_arg, &n_res, &n_iw, &n_w);
    arg.assign(static_cast<size_t>(std::max<casadi_int>(n_arg, 3)), nullptr);
    res.assign(static_cast<size_t>(std::max<casadi_int>(n_res, 1)), nullptr);
    iw.assign(static_cast<size_t>(n_iw) + 1, 0);
    w.assign(static_cast<size_t>(n_w) + 1, 0.0);
    res[0] = out.data();
  }
  void call(const Config &c) {
    arg[0] = c.q.data();
    arg[1] = c.v.data();
    arg[2] = c.a.data();
    eval(arg.data(), res.data(), iw.data(), w.data(), 0);
  }
  // CasADi's dense outputs are column-major.
  MatrixXd result() const { return Eigen::Map<const MatrixXd>(out.data(), rows, cols); }
};

static const MatrixXd &expected(const Expected &w, const std::string &kernel) {
  static MatrixXd column;
  if (kernel == "crba") return w.mass;
  if (kernel == "jacobian") return w.jacobian;
  column = kernel == "gravity" ? w.gravity : w.rnea;
  return column;
}

static bool check(std::vector<Generated> &kernels, const Export &ex, double tol) {
  bool ok = true;
  for (Generated &g : kernels) {
    Worst worst{g.kernel};
    for (long c = 0; c < static_cast<long>(ex.cfg.size()); ++c) {
      g.call(ex.cfg[c]);
      const double e = rel_err(g.result(), expected(ex.want[c], g.kernel));
      if (std::isnan(worst.err)) break;
      if (worst.at < 0 || !(e <= worst.err)) worst = {g.kernel, e, c};
    }
    const bool good = worst.err <= tol;
    ok = ok && good;
    std::printf("check casadi:%-16s worst relative error %.1e (configuration %ld) %s\n", g.kernel.c_str(), worst.err,
                worst.at, good ? "ok" : "DISAGREES");
  }
  return ok;
}

int main(int argc, char **argv) {
  const Args args = parse_args(argc, argv, "casadi_harness");
  const std::string &file = args.file;
  const bool check_only = args.check_only;
  const int samples = args.samples;
  const Export ex = read_export(file);
  const long n = ex.model.nv, m = static_cast<long>(ex.task_rows.size());
  std::vector<Generated> kernels;
  kernels.emplace_back("crba", vj_casadi_mass_matrix, vj_casadi_mass_matrix_work, n, n);
  kernels.emplace_back("jacobian", vj_casadi_jacobian, vj_casadi_jacobian_work, m, n);
  kernels.emplace_back("gravity", vj_casadi_gravity, vj_casadi_gravity_work, n, 1);
  kernels.emplace_back("rnea", vj_casadi_inverse_dynamics, vj_casadi_inverse_dynamics_work, n, 1);
  std::printf("model %s: %ld joints, %zu configurations, Pinocchio %s through CasADi-generated C\n", ex.name.c_str(), n,
              ex.cfg.size(), PINOCCHIO_VERSION);
  if (!check(kernels, ex, 1e-9)) {
    std::fprintf(stderr, "%s: the CasADi-generated C and vjoint disagree (tolerance 1e-9 relative): not timing\n",
                 file.c_str());
    return 1;
  }
  if (check_only) return 0;
  for (Generated &g : kernels) {
    const Timing t = time_kernel(ex, samples, [&](const Config &c) {
      g.call(c);
      keep(g.out[0]);
    });
    std::printf("time casadi:%s %.1f %.1f\n", g.kernel.c_str(), t.median_ns, t.fastest_ns);
    std::fflush(stdout);
  }
  return 0;
}
