#include "problems/cli/muscles_command.hpp"

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <stdexcept>

#include "dynamics/lagrangian.hpp"
#include "dynamics/model_io.hpp"
#include "dynamics/muscles/muscle_io.hpp"
#include "problems/common/atomic_file.hpp"
#include "problems/common/motion_csv.hpp"

namespace predyn {
namespace {

std::string one_line(const char* what) {
  std::string s(what);
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

std::string flag_names(std::uint8_t f) {
  std::string s;
  auto add = [&](std::uint8_t bit, const char* name) {
    if (f & bit) s += fmt::format("{}{}", s.empty() ? "" : "|", name);
  };
  add(muscles::Status::endpoint_inside, "endpoint_inside");
  add(muscles::Status::degenerate_plane, "degenerate_plane");
  add(muscles::Status::long_way, "long_way");
  add(muscles::Status::off_cylinder_end, "off_cylinder_end");
  return s;
}

}  // namespace

int run_muscles(const MusclesCommandOptions& o, std::ostream& out, std::ostream& err) {
  try {
    const Model model = load_model(o.model);
    const muscles::MuscleSet set = muscles::load_muscles(o.muscles, model);
    const Motion motion = read_motion_csv(o.motion, model);
    if (o.via_points_per_arc < 0 || o.via_points_per_arc > 1000)
      throw std::invalid_argument(fmt::format("--via-points must be in [0, 1000], got {}", o.via_points_per_arc));

    const Eigen::Index n = motion.q.rows();
    const int nl = static_cast<int>(set.lines.size());
    std::vector<std::string> length_header{"time"}, arm_header{"time"};
    for (const auto& line : set.lines) {
      length_header.push_back("L_" + line.name);
      for (int k : line.dofs) arm_header.push_back(fmt::format("r_{}:{}", line.name, model.joints[k].name));
    }
    std::vector<std::string> pull_header{"time"};
    for (const auto& line : set.lines)
      for (const char* end : {"origin", "insertion"})
        for (const char* c : {"x", "y", "z"}) pull_header.push_back(fmt::format("{}:{}_{}", line.name, end, c));
    MatX lengths(n, nl + 1), arms(n, set.total_arms + 1), pulls(n, 6 * nl + 1);
    std::string paths = "frame,time,line,point,x,y,z\n", skeleton = "frame,time,joint,parent,x,y,z\n",
                status = "frame,time,line,flags\n";
    Data data(model);
    muscles::MuscleData md(set);
    std::vector<Vec3> poly;
    double eval_seconds = 0.0;
    long flagged = 0, engaged = 0, spans = 0;
    for (Eigen::Index s = 0; s < n; ++s) {
      const double t = motion.time[static_cast<std::size_t>(s)];
      const VecX q = motion.q.row(s).transpose();
      const auto t0 = std::chrono::steady_clock::now();
      forward_kinematics(model, data, q);
      muscles::evaluate(model, data, set, md);
      eval_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      lengths(s, 0) = arms(s, 0) = pulls(s, 0) = t;
      for (int l = 0; l < nl; ++l) {
        pulls.row(s).segment<3>(1 + 6 * l) = md.origin_pull[l].transpose();
        pulls.row(s).segment<3>(4 + 6 * l) = md.insertion_pull[l].transpose();
      }
      lengths.row(s).tail(nl) = md.length.transpose();
      arms.row(s).tail(set.total_arms) = md.moment_arm.transpose();
      for (int l = 0; l < nl; ++l) {
        poly.clear();
        muscles::path_polyline(set, md, l, o.via_points_per_arc, poly);
        for (std::size_t i = 0; i < poly.size(); ++i)
          paths += fmt::format("{},{:.6g},{},{},{:.6f},{:.6f},{:.6f}\n", s, t, set.lines[l].name, i, poly[i].x(),
                               poly[i].y(), poly[i].z());
        if (md.status[l] != 0) {
          ++flagged;
          status += fmt::format("{},{:.6g},{},{}\n", s, t, set.lines[l].name, flag_names(md.status[l]));
        }
      }
      for (std::size_t j = 0; j < model.joints.size(); ++j) {
        const Vec3 x = data.A[j].topRightCorner<3, 1>();
        const int p = model.joints[j].parent;
        skeleton += fmt::format("{},{:.6g},{},{},{:.6f},{:.6f},{:.6f}\n", s, t, model.joints[j].name,
                                p < 0 ? "world" : model.joints[p].name, x.x(), x.y(), x.z());
      }
      for (int sp = 0; sp < set.total_spans; ++sp) engaged += md.wraps[sp].engaged;
      for (const auto& line : set.lines)
        for (int ob : line.span_obstacle) spans += ob >= 0;
    }

    // Everything is computed before anything is written: bad input leaves no partial output.
    std::filesystem::create_directories(o.out_dir);
    const std::filesystem::path dir(o.out_dir);
    write_file_atomically((dir / "lengths.csv").string(), format_csv(length_header, lengths));
    write_file_atomically((dir / "moment_arms.csv").string(), format_csv(arm_header, arms));
    write_file_atomically((dir / "pull.csv").string(), format_csv(pull_header, pulls));
    write_file_atomically((dir / "paths.csv").string(), paths);
    write_file_atomically((dir / "skeleton.csv").string(), skeleton);
    write_file_atomically((dir / "status.csv").string(), status);
    out << fmt::format(
        "muscles: {} action lines ({} moment arms) over {} frames, {:.1f} us per frame ({:.0f} frames/s), "
        "{:.0f}% of obstacle spans wrapped, {} line-frames flagged (status.csv); wrote {}/\n",
        nl, set.total_arms, n, 1e6 * eval_seconds / static_cast<double>(n),
        static_cast<double>(n) / std::max(eval_seconds, 1e-12), spans > 0 ? 100.0 * engaged / spans : 0.0, flagged,
        o.out_dir);
    return 0;
  } catch (const std::exception& e) {
    err << "predyn: error: " << one_line(e.what()) << '\n';
    return 2;
  }
}

}  // namespace predyn
