// The part of the Pinocchio harness that every C++ program of benches/pinocchio/ shares
// (benches/pinocchio/README.md): the export reader (the model of one spec without virtual joints,
// built with Pinocchio's addJoint / appendBodyToJoint, the benchmark configurations and vjoint's
// results at each), the check's error measure and the timing loop. Included by harness.cpp
// (Pinocchio's algorithms), casadi_codegen.cpp (the same model cast to casadi::SX, written out as
// C) and casadi_harness.cpp (that C, checked and timed).
#pragma once

#include <pinocchio/multibody.hpp>
#include <pinocchio/spatial.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace pin = pinocchio;
using Eigen::MatrixXd;
using Eigen::VectorXd;

// ------------------------------------------------------------------------------------------------
// The export: whitespace-separated tokens, each section introduced by a keyword.

struct Reader {
  std::string file;
  std::ifstream in;
  explicit Reader(const std::string &f) : file(f), in(f) {
    if (!in) fail("cannot open the file");
  }
  [[noreturn]] void fail(const std::string &what) const {
    std::cerr << file << ": error: " << what << "\n";
    std::exit(2);
  }
  void expect(const std::string &key) {
    std::string tok;
    if (!(in >> tok) || tok != key) fail("expected `" + key + "`, got `" + tok + "`");
  }
  std::string word(const std::string &field) {
    std::string tok;
    if (!(in >> tok)) fail(field + ": missing");
    return tok;
  }
  double num(const std::string &field) {
    std::string tok = word(field);
    char *end = nullptr;
    double v = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0') fail(field + ": not a number: `" + tok + "`");
    return v;
  }
  long count(const std::string &field, long lo, long hi) {
    double v = num(field);
    if (v != std::floor(v) || v < lo || v > hi)
      fail(field + ": expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return static_cast<long>(v);
  }
  VectorXd vec(const std::string &field, long n) {
    VectorXd v(n);
    for (long i = 0; i < n; ++i) v[i] = num(field);
    return v;
  }
  MatrixXd mat(const std::string &field, long r, long c) {
    MatrixXd m(r, c);
    for (long i = 0; i < r; ++i)
      for (long j = 0; j < c; ++j) m(i, j) = num(field);
    return m;
  }
  // 4x4 homogeneous, row-major, last row 0 0 0 1.
  pin::SE3 se3(const std::string &field) {
    MatrixXd h = mat(field, 4, 4);
    return pin::SE3(Eigen::Matrix3d(h.topLeftCorner<3, 3>()), Eigen::Vector3d(h.topRightCorner<3, 1>()));
  }
  // The keyword `key`, then its n numbers (`where key` names them in an error).
  VectorXd keyed_vec(const std::string &where, const std::string &key, long n) {
    expect(key);
    return vec(where + " " + key, n);
  }
  // The keyword `key`, then its r x c numbers, row-major.
  MatrixXd keyed_mat(const std::string &where, const std::string &key, long r, long c) {
    expect(key);
    return mat(where + " " + key, r, c);
  }
};

// ------------------------------------------------------------------------------------------------
// The command line every program of the harness takes: EXPORT.txt [--check-only] [--samples S].

struct Args {
  std::string file;
  bool check_only = false;
  int samples = 50;
};

// Exits with status 2 and the usage line of `program` on anything else.
static Args parse_args(int argc, char **argv, const char *program) {
  Args args;
  bool bad = false;
  for (int a = 1; a < argc && !bad; ++a) {
    std::string s = argv[a];
    if (s == "--check-only") args.check_only = true;
    else if (s == "--samples" && a + 1 < argc) args.samples = std::max(1, std::atoi(argv[++a]));
    else if (!s.empty() && s[0] != '-' && args.file.empty()) args.file = s;
    else bad = true;
  }
  if (bad || args.file.empty()) {
    std::cerr << "usage: " << program << " EXPORT.txt [--check-only] [--samples S]\n";
    std::exit(2);
  }
  return args;
}

struct Config {
  VectorXd q, v, a, tau;
  pin::SE3 target;
};

struct Expected {
  MatrixXd mass, jacobian, minv;
  VectorXd gravity, rnea, aba, osc;
};

struct Export {
  std::string name;
  pin::Model model;
  pin::JointIndex cp_joint = 0;
  pin::SE3 cp_placement = pin::SE3::Identity();
  bool cp_at_joint_origin = false;
  std::vector<int> task_rows;
  double kp = 0, kv = 0;
  std::vector<Config> cfg;
  std::vector<Expected> want;
};

static bool is_unit(const Eigen::Vector3d &a, int k) {
  for (int i = 0; i < 3; ++i)
    if (a[i] != (i == k ? 1.0 : 0.0)) return false;
  return true;
}

static Export read_export(const std::string &file) {
  Reader r(file);
  Export ex;
  r.expect("vjoint-pinocchio-export");
  r.expect("1");
  r.expect("name");
  ex.name = r.word("name");
  r.expect("dof");
  const long n = r.count("dof", 1, 64);
  r.expect("gravity");
  Eigen::Vector3d g = r.vec("gravity", 3);
  ex.model.gravity = pin::Motion(g, Eigen::Vector3d::Zero());
  VectorXd armature(n);
  pin::JointIndex parent = 0;
  for (long i = 0; i < n; ++i) {
    const std::string f = "joint " + std::to_string(i);
    r.expect("joint");
    std::string jname = r.word(f + " name");
    std::string kind = r.word(f + " kind");
    r.expect("axis");
    Eigen::Vector3d axis = r.vec(f + " axis", 3);
    r.expect("placement");
    pin::SE3 placement = r.se3(f + " placement");
    r.expect("body");
    pin::SE3 body = r.se3(f + " body");
    r.expect("mass");
    double m = r.num(f + " mass");
    r.expect("com");
    Eigen::Vector3d com = r.vec(f + " com", 3);
    r.expect("inertia");
    Eigen::Matrix3d inertia = r.mat(f + " inertia", 3, 3);
    r.expect("armature");
    armature[i] = r.num(f + " armature");
    pin::JointIndex id;
    if (kind == "revolute") {
      if (is_unit(axis, 0)) id = ex.model.addJoint(parent, pin::JointModelRX(), placement, jname);
      else if (is_unit(axis, 1)) id = ex.model.addJoint(parent, pin::JointModelRY(), placement, jname);
      else if (is_unit(axis, 2)) id = ex.model.addJoint(parent, pin::JointModelRZ(), placement, jname);
      else id = ex.model.addJoint(parent, pin::JointModelRevoluteUnaligned(axis), placement, jname);
    } else if (kind == "prismatic") {
      if (is_unit(axis, 0)) id = ex.model.addJoint(parent, pin::JointModelPX(), placement, jname);
      else if (is_unit(axis, 1)) id = ex.model.addJoint(parent, pin::JointModelPY(), placement, jname);
      else if (is_unit(axis, 2)) id = ex.model.addJoint(parent, pin::JointModelPZ(), placement, jname);
      else id = ex.model.addJoint(parent, pin::JointModelPrismaticUnaligned(axis), placement, jname);
    } else {
      r.fail(f + " kind: expected revolute or prismatic, got `" + kind + "`");
    }
    ex.model.appendBodyToJoint(id, pin::Inertia(m, com, inertia), body);
    parent = id;
  }
  ex.model.armature = armature;
  r.expect("control_point");
  ex.cp_joint = static_cast<pin::JointIndex>(r.count("control_point joint", 0, n));
  ex.cp_placement = r.se3("control_point placement");
  ex.cp_at_joint_origin = ex.cp_placement.isIdentity(0.0);
  r.expect("task_rows");
  const long m = r.count("task_rows", 1, 6);
  for (long i = 0; i < m; ++i) ex.task_rows.push_back(static_cast<int>(r.count("task row", 0, 5)));
  r.expect("gains");
  ex.kp = r.num("gains kp");
  ex.kv = r.num("gains kv");
  r.expect("configurations");
  const long k = r.count("configurations", 1, 1 << 20);
  for (long c = 0; c < k; ++c) {
    const std::string f = "configuration " + std::to_string(c);
    Config cf;
    Expected w;
    cf.q = r.keyed_vec(f, "q", n);
    cf.v = r.keyed_vec(f, "qd", n);
    cf.a = r.keyed_vec(f, "qdd", n);
    cf.tau = r.keyed_vec(f, "tau", n);
    r.expect("target");
    cf.target = r.se3(f + " target");
    w.mass = r.keyed_mat(f, "mass_matrix", n, n);
    w.jacobian = r.keyed_mat(f, "jacobian", m, n);
    w.gravity = r.keyed_vec(f, "gravity", n);
    w.rnea = r.keyed_vec(f, "inverse_dynamics", n);
    w.aba = r.keyed_vec(f, "forward_dynamics", n);
    w.minv = r.keyed_mat(f, "mass_matrix_inverse", n, n);
    w.osc = r.keyed_vec(f, "osc_step", n);
    ex.cfg.push_back(cf);
    ex.want.push_back(w);
  }
  r.expect("end");
  return ex;
}


// ------------------------------------------------------------------------------------------------
// The check's measure: the largest difference over max(1, max |vjoint|), as the criterion bench.

static double rel_err(const MatrixXd &got, const MatrixXd &want) {
  double scale = std::max(1.0, want.cwiseAbs().maxCoeff());
  return (got - want).cwiseAbs().maxCoeff() / scale;
}

struct Worst {
  std::string kernel;
  double err = 0;
  long at = -1;
};

// ------------------------------------------------------------------------------------------------
// The timing.

template <class T>
static inline void keep(T const &v) {
  asm volatile("" : : "g"(&v) : "memory");
}

struct Timing {
  double median_ns, fastest_ns;
};

static Timing time_kernel(const Export &ex, int samples, const std::function<void(const Config &)> &call) {
  using clock = std::chrono::steady_clock;
  const size_t k = ex.cfg.size();
  size_t i = 0;
  // Warm up, and size a sample at about 20 ms.
  long iters = 1;
  for (;;) {
    auto t0 = clock::now();
    for (long it = 0; it < iters; ++it) {
      call(ex.cfg[i]);
      i = (i + 1) % k;
    }
    double dt = std::chrono::duration<double>(clock::now() - t0).count();
    if (dt > 0.02) break;
    iters *= 2;
  }
  std::vector<double> per_call;
  for (int s = 0; s < samples; ++s) {
    auto t0 = clock::now();
    for (long it = 0; it < iters; ++it) {
      call(ex.cfg[i]);
      i = (i + 1) % k;
    }
    double ns = std::chrono::duration<double, std::nano>(clock::now() - t0).count();
    per_call.push_back(ns / static_cast<double>(iters));
  }
  std::sort(per_call.begin(), per_call.end());
  const size_t h = per_call.size() / 2;
  double median = per_call.size() % 2 ? per_call[h] : 0.5 * (per_call[h - 1] + per_call[h]);
  return {median, per_call.front()};
}
