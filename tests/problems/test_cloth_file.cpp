// Garment files (problems/cloth/cloth_file.hpp): the shipped studies load, a belt read from the
// file, bad input named with file:line:column, and a whole garment run (garment_run.hpp) that
// detects self-contact.
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "dynamics/cloth/mesh.hpp"
#include "dynamics/cloth/simulator.hpp"
#include "dynamics/input_error.hpp"
#include "problems/cloth/cloth_file.hpp"
#include "problems/cloth/garment_run.hpp"
#include "support/garment_files.hpp"

using namespace predyn;
using namespace predyn::cloth;
using namespace predyn::test_cloth;

namespace {

/// The InputError message of the shipped sleeve with `from` replaced by `to` (empty if it loads).
std::string error_of(const std::string& name, const std::string& from, const std::string& to) {
  std::string text = sleeve_text();
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  text.replace(pos, from.size(), to);
  try {
    load_cloth_scenario(write_temp(name, text));
  } catch (const InputError& e) {
    return e.what();
  }
  return {};
}

}  // namespace

TEST(ClothFile, ShippedStudiesLoad) {
  auto shipped = [](const char* f) { return load_cloth_scenario(std::string(PREDYN_SOURCE_DIR) + "/problems/cloth/" + f + ".yaml"); };
  for (const char* f : {"sleeve", "sleeve_mu01", "sleeve_loose", "sleeve_thick", "sleeve_fine"}) {
    const ClothScenario sc = shipped(f);
    EXPECT_EQ(sc.model.bodies.size(), 2u) << f;
    EXPECT_EQ(sc.steps, 57) << f;
    EXPECT_FALSE(sc.slide_nodes.empty()) << f;
    EXPECT_EQ(sc.model.material.compression_stiffness, 0.01) << f;                      // the tension-field membrane
    EXPECT_EQ(sc.model.solver.proximal_centre, cloth::ProximalCentre::recentred) << f;  // no drag
  }
  // the fit pair and the friction variant on the filled arm: the same arm, 1° steps to 45°
  for (const char* f : {"sleeve_filled", "sleeve_filled_loose", "sleeve_filled_mu01"}) {
    const ClothScenario sc = shipped(f);
    EXPECT_EQ(sc.steps, 45) << f;
    EXPECT_EQ(sc.model.bodies[1].semi_axes, Vec3(0.1420, 0.062, 0.060)) << f;
    EXPECT_EQ(sc.model.solver.proximal_centre, cloth::ProximalCentre::recentred) << f;
  }
  // the pants too: the hinge energy is continuous where a fold closes flat (docs/cloth.md)
  for (const char* f : {"pants_1mm", "pants_2mm"}) {
    const ClothScenario sc = shipped(f);
    EXPECT_EQ(sc.model.solver.proximal_centre, cloth::ProximalCentre::recentred) << f;
    EXPECT_EQ(sc.model.solver.proximal_scale, 1.0) << f;
  }
  EXPECT_NE(error_of("proximal", "  integration: quasi_static", "  integration: quasi_static\n  proximal_centre: middle").find("proximal_centre"),
            std::string::npos);
  EXPECT_NE(error_of("proximal_scale", "  integration: quasi_static", "  integration: quasi_static\n  proximal_scale: 0").find("proximal_scale"),
            std::string::npos);
  EXPECT_NE(error_of("slip_speed", "  friction: 0.5", "  friction: 0.5\n  slip_speed: -1").find("slip_speed"), std::string::npos);
  const std::string self_contact =
      error_of("self_contact", "  integration: quasi_static", "  integration: quasi_static\n  self_contact_distance: -0.01");
  EXPECT_NE(self_contact.find("simulation.self_contact_distance"), std::string::npos) << self_contact;
  EXPECT_EQ(self_contact.find("unknown"), std::string::npos) << self_contact;
}

// A belt read from the file: the plane's ring, ordered around it so that consecutive nodes share a
// mesh edge (the simulator checks that), with its tension.
TEST(ClothFile, BeltRingIsReadInOrderAroundTheRing) {
  std::string text = sleeve_text();
  const std::string from = "  in_plane:";
  text.replace(text.find(from), from.size(),
               "  belt:\n    - {plane: {point: [0.20, 0, 0], normal: [1, 0, 0], tolerance: 1.0e-6}, tension: 3}\n" + from);
  const ClothScenario sc = load_cloth_scenario(write_temp("belt", text));
  ASSERT_EQ(sc.model.belts.size(), 1u);
  EXPECT_EQ(sc.model.belts[0].nodes.size(), 24u);
  EXPECT_EQ(sc.model.belts[0].tension, 3.0);
  EXPECT_NO_THROW(sc.model.validate());
  ClothModel shuffled = sc.model;
  std::swap(shuffled.belts[0].nodes[0], shuffled.belts[0].nodes[5]);
  EXPECT_THROW(shuffled.validate(), std::invalid_argument);  // the swap breaks the ring of edges
}

TEST(ClothFile, BadInputNamesTheItemAndItsPosition) {
  std::string e = error_of("unknown_field", "  shear: 1.0e5", "  shear_modulus: 1.0e5");
  EXPECT_NE(e.find("unknown key 'shear_modulus'"), std::string::npos) << e;
  const std::string text = sleeve_text();
  const int shear_line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + text.find("  shear:"), '\n'));
  EXPECT_NE(e.find(".yaml:" + std::to_string(shear_line) + ":3:"), std::string::npos) << e;
  e = error_of("compression", "  compression_stiffness: 0.01", "  compression_stiffness: 1.5");
  const int compression_line =
      1 + static_cast<int>(std::count(text.begin(), text.begin() + text.find("  compression_stiffness:"), '\n'));
  EXPECT_NE(e.find("material.compression_stiffness: expected a number in [0, 1]"), std::string::npos) << e;
  EXPECT_NE(e.find(".yaml:" + std::to_string(compression_line) + ":"), std::string::npos) << e;
  e = error_of("belt_tension", "  in_plane:", "  belt:\n    - {plane: {point: [0.20, 0, 0], normal: [1, 0, 0], tolerance: 1.0e-6}, tension: -3}\n  in_plane:");
  EXPECT_NE(e.find("boundary.belt[0].tension: expected a tension >= 0 N, got -3"), std::string::npos) << e;
  e = error_of("negative_axis", "semi_axes: [0.1420, 0.043, 0.040]", "semi_axes: [0.1420, -0.043, 0.040]");
  EXPECT_NE(e.find("'forearm'"), std::string::npos) << e;
  EXPECT_NE(e.find("semi_axes must be positive"), std::string::npos) << e;
  e = error_of("factorization", "  integration: quasi_static", "  integration: quasi_static\n  factorization: dense");
  EXPECT_NE(e.find("simulation.factorization: expected auto, simplicial or supernodal, got 'dense'"), std::string::npos) << e;
  e = error_of("krylov", "  step_expansion: true", "  krylov_tolerance: 2\n  step_expansion: true");
  EXPECT_NE(e.find("simulation.krylov_tolerance: expected a value in (0, 1)"), std::string::npos) << e;
  e = error_of("membrane_hessian", "  project_predictor: true", "  membrane_hessian: exact");
  EXPECT_NE(e.find("simulation.membrane_hessian: expected tension_only or projected, got 'exact'"), std::string::npos) << e;
  e = error_of("unknown_body", "{body: forearm, point", "{body: hand, point");
  EXPECT_NE(e.find("unknown body 'hand'"), std::string::npos) << e;
  e = error_of("empty_plane", "point: [-0.30, 0, 0], normal", "point: [-0.31, 0, 0], normal");
  EXPECT_NE(e.find("selects no garment node"), std::string::npos) << e;
  // explicit meshes: a degenerate and an inverted triangle are named with their line
  const std::string mesh_start = "  tube: {start: [-0.30, 0, 0]";
  const std::string tube_line = sleeve_text().substr(sleeve_text().find(mesh_start));
  const std::string tube = tube_line.substr(0, tube_line.find('\n'));
  e = error_of("degenerate", tube,
               "  mesh:\n    nodes: [[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0]]\n    uv: [[0, 0], [1, 0], [0, 1], [2, 0]]\n"
               "    triangles:\n      - [0, 1, 2]\n      - [0, 1, 3]");
  EXPECT_NE(e.find("triangle 1 (nodes 0 1 3) is degenerate"), std::string::npos) << e;
  const int tube_at = 1 + static_cast<int>(std::count(text.begin(), text.begin() + text.find(mesh_start), '\n'));
  EXPECT_NE(e.find(".yaml:" + std::to_string(tube_at + 5) + ":"), std::string::npos) << e;  // the line "- [0, 1, 3]"
  e = error_of("inverted", tube,
               "  mesh:\n    nodes: [[0, 0, 0], [1, 0, 0], [0, 1, 0]]\n    uv: [[0, 0], [1, 0], [0, 1]]\n"
               "    triangles: [[0, 2, 1]]");
  EXPECT_NE(e.find("inverted"), std::string::npos) << e;
}

// Self-contact is detected (not resolved): two 5 × 5-node sheets, one fixed, the other brought down
// onto it by prescribed paths to a 2 mm gap. Only the last step has contact: each of the upper
// sheet's 25 nodes is 2 mm above its counterpart (the threshold here is ¼ of the 25 mm edges, and the
// next nearest pair is 25 mm apart), and the run's summary names the step where it began.
TEST(ClothCommand, SelfContactIsDetectedAndTheSummaryNamesWhereItBegan) {
  ClothMesh lower = make_sheet(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY(), 0.1, 0.1, 4, 4);
  const ClothMesh upper = make_sheet(Vec3(0, 0, 0.05), Vec3::UnitX(), Vec3::UnitY(), 0.1, 0.1, 4, 4);
  ClothScenario sc;
  sc.name = "two_sheets";
  ClothMesh& mesh = sc.model.mesh;
  const int n = lower.num_nodes();
  mesh.positions.resize(3, 2 * n);
  mesh.positions << lower.positions, upper.positions;
  mesh.triangles = lower.triangles;
  mesh.corner_uv = lower.corner_uv;
  for (std::size_t t = 0; t < upper.triangles.size(); ++t) {
    const auto& tri = upper.triangles[t];
    mesh.triangles.push_back({tri[0] + n, tri[1] + n, tri[2] + n});
    mesh.corner_uv.push_back(upper.corner_uv[t]);
  }
  sc.model.constraints.assign(2 * n, NodeConstraint{});
  for (int i = 0; i < 2 * n; ++i) {
    sc.model.constraints[i].rule = i < n ? NodeRule::fixed : NodeRule::path;
    if (i >= n) sc.model.constraints[i].velocity = Vec3(0, 0, -0.048);  // to a 2 mm gap at t = 1 s
  }
  sc.model.gravity.setZero();
  sc.duration = 1.0;
  sc.steps = 4;
  std::ostringstream sink;
  const ClothRunResult res = simulate_cloth(sc, "", true, sink);
  ASSERT_TRUE(res.converged) << res.message;
  EXPECT_EQ(res.self_contact_steps, 1);
  EXPECT_DOUBLE_EQ(res.first_self_contact_time, 1.0);
  ClothSimulator sim(sc.model);
  const StepReport apart = sim.step_to(0.75), close = sim.step_to(1.0);
  EXPECT_EQ(apart.self_contact_pairs, 0);
  EXPECT_GT(apart.self_contact_min_distance, 0.00625);  // (searched only near the threshold: here ∞)
  EXPECT_EQ(close.self_contact_pairs, n);
  EXPECT_NEAR(close.self_contact_min_distance, 0.002, 1e-9);
}
