#include "problems/cli/inverse_dynamics_command.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "dynamics/lagrangian.hpp"
#include "dynamics/model_io.hpp"
#include "dynamics/whole_body.hpp"
#include "problems/common/atomic_file.hpp"
#include "problems/common/motion_csv.hpp"
#include "problems/common/output_checks.hpp"

namespace predyn {
namespace {

/// Error messages must fit on one line (some come from libraries and may contain newlines).
std::string one_line(const char* what) {
  std::string s(what);
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

}  // namespace

int run_inverse_dynamics(const std::string& model_path, const std::string& motion_path, const std::string& out_path,
                         std::ostream& err) {
  std::optional<std::string> non_finite;
  try {
    // the output would silently replace an input (e.g. `--out walk.csv --motion walk.csv`): refuse
    check_outputs_are_not_inputs({out_path}, {{motion_path, "motion"}, {model_path, "model"}});
    const Model model = load_model(model_path);
    const Motion motion = read_motion_csv(motion_path, model);
    check_output_file(out_path);

    const int nq = model.nq;
    const Eigen::Index n = motion.q.rows();
    std::vector<std::string> header;
    header.reserve(static_cast<std::size_t>(nq) + 6);
    header.emplace_back("time");
    for (const Joint& j : model.joints) header.push_back("tau_" + j.name);
    for (const char* c : {"zmp_x", "zmp_y", "com_x", "com_y", "com_z"}) header.emplace_back(c);

    MatX out(n, nq + 6);
    Data data(model);
    VecX q(nq), qd(nq), qdd(nq);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    int no_zmp = 0;
    std::vector<char> flight(static_cast<std::size_t>(n), 0);  // per sample: no vertical ground force
    for (Eigen::Index s = 0; s < n; ++s) {
      q = motion.q.row(s).transpose();
      qd = motion.qd.row(s).transpose();
      qdd = motion.qdd.row(s).transpose();
      const VecX& tau = inverse_dynamics(model, data, q, qd, qdd);
      out(s, 0) = motion.time[static_cast<std::size_t>(s)];
      out.row(s).segment(1, nq) = tau.transpose();
      // Vertical ground force f_z = m (c̈_z − g_z); the ZMP divides by it.
      const double fz = data.G_total(3, 2) - data.e_total[3] * model.gravity[2];
      if (fz > 0.0) {
        out.row(s).segment(nq + 1, 2) = zmp(model, data).transpose();
      } else {
        out(s, nq + 1) = out(s, nq + 2) = nan;
        flight[static_cast<std::size_t>(s)] = 1;
        ++no_zmp;
      }
      out.row(s).tail(3) = (data.e_total.head<3>() / data.e_total[3]).transpose();
    }

    // every cell must be finite but the ZMP of the samples without a vertical ground force
    const std::string csv = format_csv(header, out);
    non_finite = non_finite_in_table(out_path, csv, ',', 1, [&](std::size_t row, const std::string& column) {
      return (column == "zmp_x" || column == "zmp_y") && flight[row - 1];
    });
    write_file_atomically(out_path, csv);
    if (no_zmp > 0)
      err << fmt::format(
          "predyn: warning: {} of {} samples have a vertical ground force <= 0 (flight or free fall);"
          " their zmp_x, zmp_y are nan\n",
          no_zmp, n);
  } catch (const std::exception& e) {  // InputError included: its what() is "file:line:column: message"
    err << "predyn: error: " << one_line(e.what()) << '\n';
    return 2;
  }
  if (non_finite) {
    err << "predyn: error: " << *non_finite << " (the file is written for inspection)\n";
    return 1;
  }
  return 0;
}

}  // namespace predyn
