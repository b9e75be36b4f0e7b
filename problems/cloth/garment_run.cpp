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

namespace predyn {

namespace {

using cloth::Mat3X;
using cloth::Vec3;

void append_array(fmt::memory_buffer& b, const char* name, const Mat3X& v) {
  fmt::format_to(std::back_inserter(b), "<DataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"3\" format=\"ascii\">\n", name);
  for (Eigen::Index i = 0; i < v.cols(); ++i) fmt::format_to(std::back_inserter(b), "{:.9g} {:.9g} {:.9g}\n", v(0, i), v(1, i), v(2, i));
  fmt::format_to(std::back_inserter(b), "</DataArray>\n");
}

/// ASCII VTK unstructured grid of triangles with point vectors and cell vectors.
std::string vtu(const Mat3X& points, const std::vector<std::array<int, 3>>& tris,
                const std::vector<std::pair<const char*, const Mat3X*>>& point_data,
                const std::vector<std::pair<const char*, const Mat3X*>>& cell_data) {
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

std::string pvd(const std::vector<std::pair<double, std::string>>& frames) {
  fmt::memory_buffer b;
  auto out = std::back_inserter(b);
  fmt::format_to(out, "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n");
  for (const auto& [t, f] : frames) fmt::format_to(out, "<DataSet timestep=\"{:.9g}\" file=\"{}\"/>\n", t, f);
  fmt::format_to(out, "</Collection>\n</VTKFile>\n");
  return fmt::to_string(b);
}

/// Lat-long tessellation of every body at time t.
std::string bodies_vtu(const cloth::ClothSimulator& sim, double t) {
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
  return vtu(pts, tris, {}, {{"body", &body_id}});
}

std::string garment_vtu(const cloth::ClothSimulator& sim) {
  const Mat3X& f = sim.contact_forces();
  Mat3X traction = f;
  for (Eigen::Index i = 0; i < f.cols(); ++i) traction.col(i) /= sim.nodal_area()[i];
  const Mat3X displacement = sim.positions() - sim.model().mesh.positions;
  Eigen::Matrix<double, 3, Eigen::Dynamic> strain, stress;
  sim.element_strains_stresses(strain, stress);
  const Mat3X strain3 = strain, stress3 = stress;
  return vtu(sim.positions(), sim.model().mesh.triangles,
             {{"contact_force_N", &f}, {"contact_traction_Pa", &traction}, {"displacement_m", &displacement}},
             {{"green_strain_E11_E22_2E12", &strain3}, {"pk2_stress_S11_S22_S12_Pa", &stress3}});
}

}  // namespace

namespace {

/// CHOLMOD 3 runs parts of its supernodal factorization on OpenMP threads, four of them fixed at
/// compile time (CHOLMOD_OMP_NUM_THREADS, so OMP_NUM_THREADS does not apply). On a 2-core machine
/// they only spin against the solver's thread: sleeve_fine.yaml took 50.9 s wall with them, 38.7 s
/// on one thread and 40.0 s on two. For the length of a garment run every OpenMP region is made
/// inactive (max-active-levels 0: such regions run on the encountering thread); the previous setting
/// is restored afterwards. libgomp keeps this setting per thread, so it covers CHOLMOD because the
/// simulator calls CHOLMOD on the thread that runs simulate_cloth.
class OpenMpRegionsSerial {
 public:
  OpenMpRegionsSerial() : saved_(omp_get_max_active_levels()) { omp_set_max_active_levels(0); }
  ~OpenMpRegionsSerial() { omp_set_max_active_levels(saved_); }
  OpenMpRegionsSerial(const OpenMpRegionsSerial&) = delete;
  OpenMpRegionsSerial& operator=(const OpenMpRegionsSerial&) = delete;

 private:
  int saved_;
};

}  // namespace

ClothRunResult simulate_cloth(const ClothScenario& sc, const std::string& out_dir, bool quiet, std::ostream& err) {
  const OpenMpRegionsSerial serial_cholmod;
  namespace fs = std::filesystem;
  const auto t_start = std::chrono::steady_clock::now();
  const bool write = !out_dir.empty();
  if (write) fs::create_directories(fs::path(out_dir) / "frames");
  cloth::ClothSimulator sim(sc.model);
  const auto& model = sim.model();
  ClothRunResult res;
  const cloth::BodyMotion* torque_motion = nullptr;
  for (const auto& m : model.motions)
    if (m.body == sc.torque_body) torque_motion = &m;
  // a wearer's joint angle when the file names one (pants on walking legs), else the torque body's rotation
  cloth::BodyMotion joint_angle;
  joint_angle.times = sc.angle_times;
  for (double a : sc.angle_samples_deg) joint_angle.angles.push_back(a * std::numbers::pi / 180.0);
  if (!joint_angle.times.empty()) torque_motion = &joint_angle;
  auto angle_deg = [&](double t) { return torque_motion ? torque_motion->angle_at(t) * 180.0 / std::numbers::pi : 0.0; };
  auto slide_coordinate = [&](double t) {
    if (sc.slide_body < 0) return 0.0;
    const cloth::RigidPose pose = sim.body_pose(sc.slide_body, t);
    double s = 0;
    for (int i : sc.slide_nodes) s += pose.apply_inverse(sim.positions().col(i)).x();
    return s / static_cast<double>(sc.slide_nodes.size());
  };

  std::string csv =
      "step,phase,time,angle_deg,resisting_torque_Nm,newton_iterations,lag_iterations,halvings,residual_N,"
      "membrane_energy_J,bending_energy_J,contact_energy_J,normal_force_x,normal_force_y,normal_force_z,"
      "friction_force_x,friction_force_y,friction_force_z,max_penetration_mm,contact_nodes,sliding_nodes,"
      "self_contact_pairs,self_contact_min_distance_mm,slide_mm,step_seconds,factorization_seconds,wrinkled_elements,belt_length_m,"
      "drag_fallbacks,pinch_torque_Nm\n";
  std::vector<std::pair<double, std::string>> garment_frames, body_frames;
  double slide0 = 0.0;
  std::vector<char> snapshot_taken(sc.snapshot_angles_deg.size(), 0);
  auto write_frame = [&](int index) {
    if (!write) return;
    const std::string g = fmt::format("frames/garment_{:04d}.vtu", index), b = fmt::format("frames/bodies_{:04d}.vtu", index);
    write_file_atomically((fs::path(out_dir) / g).string(), garment_vtu(sim));
    write_file_atomically((fs::path(out_dir) / b).string(), bodies_vtu(sim, sim.time()));
    garment_frames.emplace_back(sim.time(), g);
    body_frames.emplace_back(sim.time(), b);
  };
  auto finish = [&](const std::string& status) {
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    if (!write) return;
    write_file_atomically((fs::path(out_dir) / "steps.csv").string(), csv);
    write_file_atomically((fs::path(out_dir) / "garment.pvd").string(), pvd(garment_frames));
    write_file_atomically((fs::path(out_dir) / "bodies.pvd").string(), pvd(body_frames));
    nlohmann::ordered_json j;
    j["name"] = sc.name;
    j["file"] = sc.file;
    j["status"] = status;
    if (!res.message.empty()) j["message"] = res.message;
    j["nodes"] = model.mesh.num_nodes();
    j["triangles"] = model.mesh.num_triangles();
    j["steps_done"] = res.steps_done;
    j["steps"] = sc.steps;
    j["final_angle_deg"] = res.final_angle_deg;
    j["peak_resisting_torque_Nm"] = res.peak_torque;
    j["final_resisting_torque_Nm"] = res.final_torque;
    j["peak_pinch_torque_Nm"] = res.peak_pinch_torque;  // the part from fabric pinched between two bodies
    j["final_slide_mm"] = res.final_slide * 1e3;
    j["max_penetration_mm"] = res.max_penetration * 1e3;
    // detected, not resolved: the paper stops its sleeve at 57° before severe self-contact
    j["self_contact_steps"] = res.self_contact_steps;
    if (res.first_self_contact_time >= 0)
      j["first_self_contact"] = {{"time_s", res.first_self_contact_time}, {"angle_deg", res.first_self_contact_angle_deg}};
    else
      j["first_self_contact"] = nullptr;
    j["newton_iterations"] = res.newton_iterations;
    j["drag_fallbacks"] = res.drag_fallbacks;  // steps solved with the proximal term at their start
    j["factorizations"] = res.factorizations;
    j["seconds"] = res.seconds;
    j["factorization_seconds"] = res.factorization_seconds;
    j["assembly_seconds"] = res.assembly_seconds;
    j["threads"] = model.solver.threads;
    write_file_atomically((fs::path(out_dir) / "summary.json").string(), j.dump(2) + "\n");
  };
  auto record = [&](int step, const char* phase, const cloth::StepReport& rep, double seconds) {
    const cloth::RigidPose axis_pose = sc.torque_in_body_frame && sc.torque_body >= 0 ? sim.body_pose(sc.torque_body, rep.time)
                                                                                      : cloth::RigidPose{};
    const Eigen::Vector3d torque_point = axis_pose.apply(sc.torque_point), torque_axis = axis_pose.rotation * sc.torque_axis;
    const double torque = sc.torque_body >= 0 ? sim.resisting_torque(sc.torque_body, torque_point, torque_axis) : 0.0;
    // its part from fabric pinched between two overlapping bodies (ClothSimulator::pinch_torque)
    const double pinch = sc.torque_body >= 0 ? sim.pinch_torque(sc.torque_body, torque_point, torque_axis) : 0.0;
    const double ang = angle_deg(rep.time);
    if (std::strcmp(phase, "motion") == 0) {
      res.peak_pinch_torque = std::max(res.peak_pinch_torque, pinch);
      res.max_penetration = std::max(res.max_penetration, rep.max_penetration);
      if (rep.self_contact_pairs > 0 && res.self_contact_steps++ == 0) {
        res.first_self_contact_time = rep.time;
        res.first_self_contact_angle_deg = ang;
      }
    }
    const double slide = slide_coordinate(rep.time) - slide0;
    res.newton_iterations += rep.newton_iterations;
    res.factorizations += rep.factorizations;
    res.factorization_seconds += rep.factorization_seconds;
    res.assembly_seconds += rep.assembly_seconds;
    fmt::format_to(std::back_inserter(csv),
                   "{},{},{:.6g},{:.6g},{:.9g},{},{},{},{:.3e},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},"
                   "{:.9g},{:.6g},{},{},{},{:.6g},{:.6g},{:.4f},{:.4f},{},{:.6g},{},{:.9g}\n",
                   step, phase, rep.time, ang, torque, rep.newton_iterations, rep.lag_iterations, rep.halvings,
                   rep.residual, rep.membrane_energy, rep.bending_energy, rep.contact_energy, rep.normal_force.x(),
                   rep.normal_force.y(), rep.normal_force.z(), rep.friction_force.x(), rep.friction_force.y(),
                   rep.friction_force.z(), rep.max_penetration * 1e3, rep.contact_nodes, rep.sliding_nodes,
                   rep.self_contact_pairs,
                   std::isfinite(rep.self_contact_min_distance) ? rep.self_contact_min_distance * 1e3 : -1.0,
                   slide * 1e3, seconds, rep.factorization_seconds, rep.wrinkled_elements, rep.belt_length,
                   rep.drag_fallbacks, pinch);
    res.drag_fallbacks += rep.drag_fallbacks;
    if (!quiet)
      err << fmt::format(
          "cloth {}: {} {:>4}/{}  t {:.4f} s  angle {:5.1f}°  torque {:+.5f} N·m  Newton {:2d} (lags {})"
          "  pen {:.3f} mm  contact {:4d}  slide {:+.1f} mm  self-contact {}  {:.2f} s (factor {:.2f}, assembly {:.2f})\n",
          sc.name, phase, step, std::strcmp(phase, "settle") == 0 ? sc.settle_steps : sc.steps, rep.time,
          ang, torque, rep.newton_iterations, rep.lag_iterations, rep.max_penetration * 1e3,
          rep.contact_nodes, slide * 1e3, rep.self_contact_pairs, seconds, rep.factorization_seconds,
          rep.assembly_seconds);
    return std::make_pair(ang, torque);
  };
  auto timed_step = [&](double t, cloth::StepReport& rep) {
    const auto t0 = std::chrono::steady_clock::now();
    rep = sim.step_to(t);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  int frame = 0;
  write_frame(frame++);  // the initial placement
  try {
    cloth::StepReport rep;
    for (int k = 1; k <= sc.settle_steps; ++k) {
      const double s = timed_step(0.0, rep);
      record(k, "settle", rep, s);
    }
    if (sc.settle_steps == 0) {
      const double s = timed_step(0.0, rep);
      record(0, "settle", rep, s);
    }
    slide0 = slide_coordinate(0.0);
    write_frame(frame++);  // settled
    for (int k = 1; k <= sc.steps; ++k) {
      const double t = sc.duration * k / sc.steps;
      const double s = timed_step(t, rep);
      const auto [ang, torque] = record(k, "motion", rep, s);
      res.steps_done = k;
      res.angle_deg.push_back(ang);
      res.torque.push_back(torque);
      res.slide.push_back(slide_coordinate(t) - slide0);
      res.peak_torque = std::max(res.peak_torque, torque);
      res.final_torque = torque;
      res.final_angle_deg = ang;
      res.final_slide = res.slide.back();
      bool snapshot = k % (sc.frames_every > 0 ? sc.frames_every : 1) == 0 || k == sc.steps;
      const double dang = sc.steps > 0 ? std::abs(angle_deg(t) - angle_deg(sc.duration * (k - 1) / sc.steps)) : 0.0;
      for (std::size_t a = 0; a < sc.snapshot_angles_deg.size(); ++a)
        if (!snapshot_taken[a] && std::abs(ang - sc.snapshot_angles_deg[a]) <= 0.5 * dang + 1e-9) {
          snapshot_taken[a] = 1;
          snapshot = true;
        }
      if (snapshot) write_frame(frame++);
    }
  } catch (const cloth::StepFailure& e) {
    res.converged = false;
    res.message = e.what();
    finish("failed");
    return res;
  }
  finish("done");
  return res;
}

}  // namespace predyn
