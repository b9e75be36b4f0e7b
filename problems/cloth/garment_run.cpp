#include "problems/cloth/garment_run.hpp"

#include <fmt/format.h>

#include <omp.h>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>

#include "problems/common/atomic_file.hpp"
#include "problems/common/output_checks.hpp"

namespace predyn {

namespace {

using cloth::Mat3X;
using cloth::Vec3;

/// One named 3-vector DataArray of a VTK file, a row per point or cell.
void append_array(fmt::memory_buffer& b, const char* name, const Mat3X& v) {
  fmt::format_to(std::back_inserter(b), "<DataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"3\" format=\"ascii\">\n", name);
  for (Eigen::Index i = 0; i < v.cols(); ++i) fmt::format_to(std::back_inserter(b), "{:.9g} {:.9g} {:.9g}\n", v(0, i), v(1, i), v(2, i));
  fmt::format_to(std::back_inserter(b), "</DataArray>\n");
}

/// Throws NonFiniteOutput naming `file`, the array and the point or cell of its first non-finite entry.
void check_finite(const std::string& file, const char* name, const char* what, const Mat3X& v) {
  if (v.allFinite()) return;
  for (Eigen::Index i = 0; i < v.cols(); ++i)
    if (!v.col(i).allFinite())
      throw NonFiniteOutput(fmt::format("{}: {} {} of array '{}' is ({}, {}, {}), not finite", file, what, i, name,
                                        v(0, i), v(1, i), v(2, i)));
}

/// ASCII VTK unstructured grid of triangles with point vectors and cell vectors, to be written to
/// `file`; NonFiniteOutput when an entry is not finite.
std::string vtu(const std::string& file, const Mat3X& points, const std::vector<std::array<int, 3>>& tris,
                const std::vector<std::pair<const char*, const Mat3X*>>& point_data,
                const std::vector<std::pair<const char*, const Mat3X*>>& cell_data) {
  check_finite(file, "Points", "point", points);
  for (const auto& [name, v] : point_data) check_finite(file, name, "point", *v);
  for (const auto& [name, v] : cell_data) check_finite(file, name, "cell", *v);
  fmt::memory_buffer b;
  auto out = std::back_inserter(b);
  fmt::format_to(out,
                 "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
                 "<UnstructuredGrid>\n<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n",
                 points.cols(), tris.size());
  fmt::format_to(out, "<PointData>\n");
  for (const auto& [name, v] : point_data) append_array(b, name, *v);
  fmt::format_to(out, "</PointData>\n<CellData>\n");
  for (const auto& [name, v] : cell_data) append_array(b, name, *v);
  fmt::format_to(out, "</CellData>\n<Points>\n");
  append_array(b, "Points", points);
  fmt::format_to(out, "</Points>\n<Cells>\n<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n");
  for (const auto& t : tris) fmt::format_to(out, "{} {} {}\n", t[0], t[1], t[2]);
  fmt::format_to(out, "</DataArray>\n<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n");
  for (std::size_t k = 0; k < tris.size(); ++k) fmt::format_to(out, "{}\n", 3 * (k + 1));
  fmt::format_to(out, "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
  for (std::size_t k = 0; k < tris.size(); ++k) fmt::format_to(out, "5\n");
  fmt::format_to(out, "</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
  return fmt::to_string(b);
}

/// ParaView collection of frames: (time, file) pairs.
std::string pvd(const std::vector<std::pair<double, std::string>>& frames) {
  fmt::memory_buffer b;
  auto out = std::back_inserter(b);
  fmt::format_to(out, "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n");
  for (const auto& [t, f] : frames) fmt::format_to(out, "<DataSet timestep=\"{:.9g}\" file=\"{}\"/>\n", t, f);
  fmt::format_to(out, "</Collection>\n</VTKFile>\n");
  return fmt::to_string(b);
}

/// Lat-long tessellation of every body at time t (its frame to be written to `file`).
std::string bodies_vtu(const std::string& file, const cloth::ClothSimulator& sim, double t) {
  const int nlat = 12, nlon = 24;
  const auto& bodies = sim.model().bodies;
  Mat3X pts(3, static_cast<Eigen::Index>(bodies.size()) * (nlat + 1) * nlon);
  std::vector<std::array<int, 3>> tris;
  Mat3X id(3, 0);
  int base = 0;
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    const cloth::RigidPose pose = sim.body_pose(static_cast<int>(b), t);
    for (int i = 0; i <= nlat; ++i)
      for (int j = 0; j < nlon; ++j) {
        const double th = std::numbers::pi * i / nlat, ph = 2 * std::numbers::pi * j / nlon;
        const Vec3 a = bodies[b].semi_axes;
        pts.col(base + i * nlon + j) =
            pose.apply(Vec3(a[0] * std::cos(th), a[1] * std::sin(th) * std::cos(ph), a[2] * std::sin(th) * std::sin(ph)));
      }
    for (int i = 0; i < nlat; ++i)
      for (int j = 0; j < nlon; ++j) {
        const int p = base + i * nlon + j, q = base + i * nlon + (j + 1) % nlon;
        tris.push_back({p, p + nlon, q + nlon});
        tris.push_back({p, q + nlon, q});
      }
    base += (nlat + 1) * nlon;
  }
  Mat3X body_id(3, static_cast<Eigen::Index>(tris.size()));
  for (std::size_t k = 0; k < tris.size(); ++k) body_id.col(static_cast<Eigen::Index>(k)).setConstant(static_cast<double>(k / (2 * nlat * nlon)));
  return vtu(file, pts, tris, {}, {{"body", &body_id}});
}

/// The garment's current shape with contact forces and tractions, displacements, strains and
/// stresses (its frame to be written to `file`).
std::string garment_vtu(const std::string& file, const cloth::ClothSimulator& sim) {
  const Mat3X& f = sim.contact_forces();
  Mat3X traction = f;
  for (Eigen::Index i = 0; i < f.cols(); ++i) traction.col(i) /= sim.nodal_area()[i];
  const Mat3X displacement = sim.positions() - sim.model().mesh.positions;
  Eigen::Matrix<double, 3, Eigen::Dynamic> strain, stress;
  sim.element_strains_stresses(strain, stress);
  const Mat3X strain3 = strain, stress3 = stress;
  return vtu(file, sim.positions(), sim.model().mesh.triangles,
             {{"contact_force_N", &f}, {"contact_traction_Pa", &traction}, {"displacement_m", &displacement}},
             {{"green_strain_E11_E22_2E12", &strain3}, {"pk2_stress_S11_S22_S12_Pa", &stress3}});
}

}  // namespace

namespace {

/// CHOLMOD 3 runs parts of its supernodal factorization on OpenMP threads, four of them fixed at
/// compile time (CHOLMOD_OMP_NUM_THREADS, so OMP_NUM_THREADS does not apply). On a 2-core machine
/// they only spin against the solver's thread: sleeve_fine.yaml runs in 50.9 s wall with them,
/// 38.7 s on one thread and 40.0 s on two. For the length of a garment run every OpenMP region is
/// made inactive (max-active-levels 0: such regions run on the encountering thread), and the
/// caller's setting comes back at the end of the run. libgomp keeps this setting per thread, so it
/// covers CHOLMOD because the simulator calls CHOLMOD on the thread that runs simulate_cloth.
class OpenMpRegionsSerial {
 public:
  OpenMpRegionsSerial() : saved_(omp_get_max_active_levels()) { omp_set_max_active_levels(0); }
  ~OpenMpRegionsSerial() { omp_set_max_active_levels(saved_); }
  OpenMpRegionsSerial(const OpenMpRegionsSerial&) = delete;
  OpenMpRegionsSerial& operator=(const OpenMpRegionsSerial&) = delete;

 private:
  int saved_;
};

/// steps.csv's header: one row per settle and motion step.
constexpr const char* kStepsCsvHeader =
    "step,phase,time,angle_deg,resisting_torque_Nm,newton_iterations,lag_iterations,halvings,residual_N,"
    "membrane_energy_J,bending_energy_J,contact_energy_J,normal_force_x,normal_force_y,normal_force_z,"
    "friction_force_x,friction_force_y,friction_force_z,max_penetration_mm,contact_nodes,sliding_nodes,"
    "self_contact_pairs,self_contact_min_distance_mm,slide_mm,step_seconds,factorization_seconds,wrinkled_elements,belt_length_m,"
    "drag_fallbacks,pinch_torque_Nm\n";

/// What one step reports: its row of steps.csv and its progress line.
struct StepLine {
  int step;
  const char* phase;
  const cloth::StepReport& rep;
  double seconds, ang, torque, pinch, slide;
};

/// One garment run: the simulator, the result it fills in, the steps.csv text and the frames
/// written, kept together because every step updates all of them.
class GarmentRun {
 public:
  GarmentRun(const ClothScenario& sc, const std::string& out_dir, bool quiet, std::ostream& err,
             std::chrono::steady_clock::time_point t_start)
      : sc_(sc),
        out_dir_(out_dir),
        quiet_(quiet),
        err_(err),
        t_start_(t_start),
        write_(!out_dir.empty()),
        sim_(sc.model),
        snapshot_taken_(sc.snapshot_angles_deg.size(), 0) {
    choose_reported_angle();
  }
  GarmentRun(const GarmentRun&) = delete;
  GarmentRun& operator=(const GarmentRun&) = delete;

  /// Settles, then runs the motion; a step that fails, or a result that is not finite (a row of
  /// steps.csv, a frame), ends the run with status "failed".
  ClothRunResult run() {
    try {
      write_frame(frame_++);  // the initial placement
      cloth::StepReport rep;
      settle(rep);
      slide0_ = slide_coordinate(0.0);
      write_frame(frame_++);  // settled
      for (int k = 1; k <= sc_.steps; ++k) motion_step(k, rep);
    } catch (const cloth::StepFailure& e) {
      return failed(e.what());
    } catch (const NonFiniteOutput& e) {
      return failed(e.what());
    }
    finish("done");
    return res_;
  }

 private:
  /// The angle reported per step: a wearer's joint angle when the file names one (pants on walking
  /// legs), else the torque body's rotation.
  void choose_reported_angle() {
    for (const auto& m : sim_.model().motions)
      if (m.body == sc_.torque_body) torque_motion_ = &m;
    joint_angle_.times = sc_.angle_times;
    for (double a : sc_.angle_samples_deg) joint_angle_.angles.push_back(a * std::numbers::pi / 180.0);
    if (!joint_angle_.times.empty()) torque_motion_ = &joint_angle_;
  }

  /// The reported angle at time t in degrees (0 when no motion gives one).
  double angle_deg(double t) const { return torque_motion_ ? torque_motion_->angle_at(t) * 180.0 / std::numbers::pi : 0.0; }

  /// Mean coordinate of the tracked nodes along the slide body's first axis (0 without a slide body).
  double slide_coordinate(double t) const {
    if (sc_.slide_body < 0) return 0.0;
    const cloth::RigidPose pose = sim_.body_pose(sc_.slide_body, t);
    double s = 0;
    for (int i : sc_.slide_nodes) s += pose.apply_inverse(sim_.positions().col(i)).x();
    return s / static_cast<double>(sc_.slide_nodes.size());
  }

  /// Ends the run as failed with `message`; what was computed so far is written.
  ClothRunResult failed(const std::string& message) {
    res_.converged = false;
    res_.message = message;
    finish("failed");
    return res_;
  }

  /// Writes the garment's and the bodies' frames `index` (when there is an output folder) and lists
  /// them for the .pvd files; NonFiniteOutput (nothing written) when a frame is not finite.
  void write_frame(int index) {
    namespace fs = std::filesystem;
    if (!write_) return;
    const std::string g = fmt::format("frames/garment_{:04d}.vtu", index), b = fmt::format("frames/bodies_{:04d}.vtu", index);
    const std::string gp = (fs::path(out_dir_) / g).string(), bp = (fs::path(out_dir_) / b).string();
    const std::string gv = garment_vtu(gp, sim_), bv = bodies_vtu(bp, sim_, sim_.time());
    write_file_atomically(gp, gv);
    write_file_atomically(bp, bv);
    garment_frames_.emplace_back(sim_.time(), g);
    body_frames_.emplace_back(sim_.time(), b);
  }

  /// Settling at t = 0: the file's settle steps, or a single one when it asks for none.
  void settle(cloth::StepReport& rep) {
    for (int k = 1; k <= sc_.settle_steps; ++k) {
      const double s = timed_step(0.0, rep);
      record(k, "settle", rep, s);
    }
    if (sc_.settle_steps == 0) {
      const double s = timed_step(0.0, rep);
      record(0, "settle", rep, s);
    }
  }

  /// Motion step k of sc.steps: advance, record, update the per-step results, write a frame when one is due.
  void motion_step(int k, cloth::StepReport& rep) {
    const double t = sc_.duration * k / sc_.steps;
    const double s = timed_step(t, rep);
    const auto [ang, torque] = record(k, "motion", rep, s);
    res_.steps_done = k;
    res_.angle_deg.push_back(ang);
    res_.torque.push_back(torque);
    res_.slide.push_back(slide_coordinate(t) - slide0_);
    res_.peak_torque = std::max(res_.peak_torque, torque);
    res_.final_torque = torque;
    res_.final_angle_deg = ang;
    res_.final_slide = res_.slide.back();
    if (frame_due(k, ang, t)) write_frame(frame_++);
  }

  /// A frame every frames_every steps and at the last step, and at the step closest to each requested snapshot angle.
  bool frame_due(int k, double ang, double t) {
    bool snapshot = k % (sc_.frames_every > 0 ? sc_.frames_every : 1) == 0 || k == sc_.steps;
    const double dang = sc_.steps > 0 ? std::abs(angle_deg(t) - angle_deg(sc_.duration * (k - 1) / sc_.steps)) : 0.0;
    for (std::size_t a = 0; a < sc_.snapshot_angles_deg.size(); ++a)
      if (!snapshot_taken_[a] && std::abs(ang - sc_.snapshot_angles_deg[a]) <= 0.5 * dang + 1e-9) {
        snapshot_taken_[a] = 1;
        snapshot = true;
      }
    return snapshot;
  }

  /// Advances the simulator to t; returns the step's wall time in seconds.
  double timed_step(double t, cloth::StepReport& rep) {
    const auto t0 = std::chrono::steady_clock::now();
    rep = sim_.step_to(t);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  /// Reports one step (result totals, steps.csv row, progress line); returns its angle and resisting torque.
  std::pair<double, double> record(int step, const char* phase, const cloth::StepReport& rep, double seconds) {
    const auto [torque, pinch] = torques_at(rep.time);
    const double ang = angle_deg(rep.time);
    if (std::strcmp(phase, "motion") == 0) note_motion_extremes(rep, pinch, ang);
    const double slide = slide_coordinate(rep.time) - slide0_;
    add_step_totals(rep);
    const StepLine line{step, phase, rep, seconds, ang, torque, pinch, slide};
    append_csv_row(line);
    if (!quiet_) print_progress(line);
    return std::make_pair(ang, torque);
  }

  /// The torque body's resisting torque about the reported axis at time t (the axis moves with the
  /// body when it is a wearer's joint), and its part from fabric pinched between two overlapping
  /// bodies (ClothSimulator::pinch_torque); both 0 without a torque body.
  std::pair<double, double> torques_at(double time) const {
    const cloth::RigidPose axis_pose = sc_.torque_in_body_frame && sc_.torque_body >= 0 ? sim_.body_pose(sc_.torque_body, time)
                                                                                        : cloth::RigidPose{};
    const Eigen::Vector3d torque_point = axis_pose.apply(sc_.torque_point), torque_axis = axis_pose.rotation * sc_.torque_axis;
    const double torque = sc_.torque_body >= 0 ? sim_.resisting_torque(sc_.torque_body, torque_point, torque_axis) : 0.0;
    const double pinch = sc_.torque_body >= 0 ? sim_.pinch_torque(sc_.torque_body, torque_point, torque_axis) : 0.0;
    return {torque, pinch};
  }

  /// Peaks over the motion steps: pinch torque, penetration, and the first step with self-contact.
  void note_motion_extremes(const cloth::StepReport& rep, double pinch, double ang) {
    res_.peak_pinch_torque = std::max(res_.peak_pinch_torque, pinch);
    res_.max_penetration = std::max(res_.max_penetration, rep.max_penetration);
    if (rep.self_contact_pairs > 0 && res_.self_contact_steps++ == 0) {
      res_.first_self_contact_time = rep.time;
      res_.first_self_contact_angle_deg = ang;
    }
  }

  /// Sums over every step (settle and motion): iterations, factorizations, timings, drag fallbacks.
  void add_step_totals(const cloth::StepReport& rep) {
    res_.newton_iterations += rep.newton_iterations;
    res_.factorizations += rep.factorizations;
    res_.factorization_seconds += rep.factorization_seconds;
    res_.assembly_seconds += rep.assembly_seconds;
    res_.drag_fallbacks += rep.drag_fallbacks;
  }

  /// The step's row of steps.csv (columns of kStepsCsvHeader; no self-contact: min distance −1).
  /// Every cell must be finite: the row is kept, and NonFiniteOutput names its first bad cell.
  void append_csv_row(const StepLine& l) {
    const cloth::StepReport& rep = l.rep;
    const std::size_t row_start = csv_.size();
    fmt::format_to(std::back_inserter(csv_),
                   "{},{},{:.6g},{:.6g},{:.9g},{},{},{},{:.3e},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},"
                   "{:.9g},{:.6g},{},{},{},{:.6g},{:.6g},{:.4f},{:.4f},{},{:.6g},{},{:.9g}\n",
                   l.step, l.phase, rep.time, l.ang, l.torque, rep.newton_iterations, rep.lag_iterations, rep.halvings,
                   rep.residual, rep.membrane_energy, rep.bending_energy, rep.contact_energy, rep.normal_force.x(),
                   rep.normal_force.y(), rep.normal_force.z(), rep.friction_force.x(), rep.friction_force.y(),
                   rep.friction_force.z(), rep.max_penetration * 1e3, rep.contact_nodes, rep.sliding_nodes,
                   rep.self_contact_pairs,
                   std::isfinite(rep.self_contact_min_distance) ? rep.self_contact_min_distance * 1e3 : -1.0,
                   l.slide * 1e3, l.seconds, rep.factorization_seconds, rep.wrinkled_elements, rep.belt_length,
                   rep.drag_fallbacks, l.pinch);
    ++rows_;
    const std::string row = std::string(kStepsCsvHeader) + csv_.substr(row_start);
    if (auto cell = first_non_finite_cell(row)) {
      cell->line = rows_ + 1;
      cell->row = rows_;
      throw NonFiniteOutput(describe_non_finite(steps_csv_name(), *cell));
    }
  }

  /// steps.csv's path (its bare name without an output folder), for messages.
  std::string steps_csv_name() const {
    return write_ ? (std::filesystem::path(out_dir_) / "steps.csv").string() : std::string("steps.csv");
  }

  /// The step's progress line on err.
  void print_progress(const StepLine& l) {
    const cloth::StepReport& rep = l.rep;
    err_ << fmt::format(
        "cloth {}: {} {:>4}/{}  t {:.4f} s  angle {:5.1f}°  torque {:+.5f} N·m  Newton {:2d} (lags {})"
        "  pen {:.3f} mm  contact {:4d}  slide {:+.1f} mm  self-contact {}  {:.2f} s (factor {:.2f}, assembly {:.2f})\n",
        sc_.name, l.phase, l.step, std::strcmp(l.phase, "settle") == 0 ? sc_.settle_steps : sc_.steps, rep.time,
        l.ang, l.torque, rep.newton_iterations, rep.lag_iterations, rep.max_penetration * 1e3,
        rep.contact_nodes, l.slide * 1e3, rep.self_contact_pairs, l.seconds, rep.factorization_seconds,
        rep.assembly_seconds);
  }

  /// Ends the run: its wall time, and (with an output folder) steps.csv, the .pvd collections and
  /// summary.json. A summary number that is not finite fails the run (it names the number).
  void finish(const std::string& status) {
    namespace fs = std::filesystem;
    res_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start_).count();
    const std::string summary_path = write_ ? (fs::path(out_dir_) / "summary.json").string() : "summary.json";
    nlohmann::ordered_json j = summary_json(status);
    if (auto bad = non_finite_in_json(summary_path, j); bad && res_.converged) {
      res_.converged = false;
      res_.message = *bad;
      j = summary_json("failed");
    }
    if (!write_) return;
    write_file_atomically((fs::path(out_dir_) / "steps.csv").string(), csv_);
    write_file_atomically((fs::path(out_dir_) / "garment.pvd").string(), pvd(garment_frames_));
    write_file_atomically((fs::path(out_dir_) / "bodies.pvd").string(), pvd(body_frames_));
    write_file_atomically(summary_path, j.dump(2) + "\n");
  }

  /// summary.json: the run's status, size, peaks and final values, self-contact, solver counts and timings.
  nlohmann::ordered_json summary_json(const std::string& status) const {
    const auto& model = sim_.model();
    nlohmann::ordered_json j;
    j["name"] = sc_.name;
    j["file"] = sc_.file;
    j["status"] = status;
    if (!res_.message.empty()) j["message"] = res_.message;
    j["nodes"] = model.mesh.num_nodes();
    j["triangles"] = model.mesh.num_triangles();
    j["steps_done"] = res_.steps_done;
    j["steps"] = sc_.steps;
    j["final_angle_deg"] = res_.final_angle_deg;
    j["peak_resisting_torque_Nm"] = res_.peak_torque;
    j["final_resisting_torque_Nm"] = res_.final_torque;
    j["peak_pinch_torque_Nm"] = res_.peak_pinch_torque;  // the part from fabric pinched between two bodies
    j["final_slide_mm"] = res_.final_slide * 1e3;
    j["max_penetration_mm"] = res_.max_penetration * 1e3;
    // detected, not resolved: the paper stops its sleeve at 57° before severe self-contact
    j["self_contact_steps"] = res_.self_contact_steps;
    if (res_.first_self_contact_time >= 0)
      j["first_self_contact"] = {{"time_s", res_.first_self_contact_time}, {"angle_deg", res_.first_self_contact_angle_deg}};
    else
      j["first_self_contact"] = nullptr;
    j["newton_iterations"] = res_.newton_iterations;
    j["drag_fallbacks"] = res_.drag_fallbacks;  // steps solved with the proximal term at their start
    j["factorizations"] = res_.factorizations;
    j["seconds"] = res_.seconds;
    j["factorization_seconds"] = res_.factorization_seconds;
    j["assembly_seconds"] = res_.assembly_seconds;
    j["threads"] = model.solver.threads;
    return j;
  }

  const ClothScenario& sc_;
  const std::string& out_dir_;
  const bool quiet_;
  std::ostream& err_;
  const std::chrono::steady_clock::time_point t_start_;
  const bool write_;  ///< an output folder is given
  cloth::ClothSimulator sim_;
  ClothRunResult res_;
  const cloth::BodyMotion* torque_motion_ = nullptr;  ///< the motion whose angle each step reports
  cloth::BodyMotion joint_angle_;                     ///< a wearer's joint angle over time
  std::string csv_ = kStepsCsvHeader;
  std::vector<std::pair<double, std::string>> garment_frames_, body_frames_;
  double slide0_ = 0.0;  ///< slide coordinate after settling, the zero of slide_mm
  std::vector<char> snapshot_taken_;
  int frame_ = 0;         ///< index of the next frame
  std::size_t rows_ = 0;  ///< rows of steps.csv so far
};

}  // namespace

ClothRunResult simulate_cloth(const ClothScenario& sc, const std::string& out_dir, bool quiet, std::ostream& err) {
  const OpenMpRegionsSerial serial_cholmod;
  const auto t_start = std::chrono::steady_clock::now();
  if (!out_dir.empty()) std::filesystem::create_directories(std::filesystem::path(out_dir) / "frames");
  GarmentRun run(sc, out_dir, quiet, err, t_start);
  return run.run();
}

}  // namespace predyn
