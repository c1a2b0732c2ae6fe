// Work-precision of the 1D two-fluid solver on the scipy anchor's benchmark case
// (../shared/anchors/twofluid-scipy/README.md): U = 0.03 m/s, P' = 3 Pa, mu_p = 1 Pa s,
// periodic L = 0.05 m, phi = phi0 + 0.02 cos(2 pi x/L), v = 0, t_end = 10 s. Error: relative
// L2 of phi at t = 2 s and 10 s against the anchor's converged reference (3200 cell
// averages, restricted to N cells by exact averaging: N must divide 3200).
// usage: twofluid_work_precision REF.csv METHOD SCHEME N[,N...] RTOL[,RTOL...] [REPS]
// prints CSV: method,scheme,cells,rtol,wall_s (median of REPS),err_t2,err_t10,steps,rhs,jac
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>

#include "voidwave/twofluid/column.hpp"
#include "voidwave/twofluid/integrator.hpp"

using namespace voidwave;

namespace {
std::vector<double> split(const std::string& s) {
  std::vector<double> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');) out.push_back(std::stod(item));
  return out;
}

double relative_l2(const std::vector<double>& phi, const std::vector<double>& ref_fine) {
  const std::size_t n = phi.size(), r = ref_fine.size() / n;
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    double avg = 0.0;
    for (std::size_t j = 0; j < r; ++j) avg += ref_fine[i * r + j];
    avg /= static_cast<double>(r);
    num += (phi[i] - avg) * (phi[i] - avg);
    den += avg * avg;
  }
  return std::sqrt(num / den);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 6) {
    std::cerr << "usage: " << argv[0] << " REF.csv METHOD SCHEME N[,N...] RTOL[,RTOL...] [REPS]\n";
    return 2;
  }
  std::vector<double> ref2, ref10;
  std::ifstream ref(argv[1]);
  for (std::string line; std::getline(ref, line);) {
    if (line.empty() || line[0] == '#') continue;
    const std::vector<double> v = split(line);
    ref2.push_back(v[1]), ref10.push_back(v[2]);
  }
  const twofluid::TimeMethod method = twofluid::time_method_from_name(argv[2]);
  const twofluid::Scheme scheme = twofluid::scheme_from_name(argv[3]);
  const int reps = argc > 6 ? std::stoi(argv[6]) : 3;
  const double atol_factor = argc > 7 ? std::stod(argv[7]) : 1e-3;  // atol = rtol * factor
  std::cout << "method,scheme,cells,rtol,wall_s,err_t2,err_t10,steps,rhs,jac\n";
  for (double nd : split(argv[4])) {
    const int n = static_cast<int>(nd);
    if (3200 % n != 0) {
      std::cerr << "N = " << n << " does not divide 3200\n";
      return 2;
    }
    for (double rtol : split(argv[5])) {
      std::vector<double> walls;
      double e2 = 0.0, e10 = 0.0;
      twofluid::IntegratorStats st;
      for (int rep = 0; rep < reps; ++rep) {
        const auto t0 = std::chrono::steady_clock::now();
        twofluid::ColumnParameters p;
        p.boundary = twofluid::Boundary::periodic;
        p.scheme = scheme;
        p.length = 0.05;
        p.cells = n;
        const twofluid::TwoFluidColumn col(p);
        const double phi0 =
            twofluid::uniform_solid_fraction(p.suspension, p.closures, p.superficial_velocity);
        twofluid::IntegratorOptions o;
        o.method = method;
        o.relative_tolerance = rtol;
        o.absolute_tolerance = rtol * atol_factor;
        twofluid::ColumnIntegrator in(col, col.cosine_state(phi0, 0.02, 1), 0.0, o);
        std::vector<double> phi(n);
        in.advance_to(2.0);
        for (int i = 0; i < n; ++i) phi[i] = in.state()[2 * i];
        e2 = relative_l2(phi, ref2);
        in.advance_to(10.0);
        for (int i = 0; i < n; ++i) phi[i] = in.state()[2 * i];
        e10 = relative_l2(phi, ref10);
        walls.push_back(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        st = in.stats();
      }
      std::sort(walls.begin(), walls.end());
      std::cout << to_string(method) << ',' << to_string(scheme) << ',' << n << ',' << rtol << ','
                << walls[walls.size() / 2] << ',' << e2 << ',' << e10 << ',' << st.steps << ','
                << st.rhs_evaluations + st.implicit_rhs_evaluations << ','
                << st.jacobian_evaluations << "\n";
    }
  }
  return 0;
}
