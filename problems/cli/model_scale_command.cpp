#include "problems/cli/model_scale_command.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "dynamics/input_error.hpp"
#include "dynamics/input_file.hpp"
#include "dynamics/model_io.hpp"
#include "dynamics/model_scaling.hpp"
#include "problems/common/atomic_file.hpp"
#include "problems/common/output_checks.hpp"

namespace predyn {
namespace {

namespace fs = std::filesystem;

/// Multiplies the numbers under the length keys of a muscle file's node tree by `factor`.
void scale_lengths(YAML::Node node, double factor) {
  if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) scale_lengths(node[i], factor);
    return;
  }
  if (!node.IsMap()) return;
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string key = it->first.as<std::string>();
    YAML::Node value = it->second;
    if (key == "at" || key == "centre") {
      for (std::size_t i = 0; i < value.size(); ++i) value[i] = value[i].as<double>() * factor;
    } else if (key == "radius" || key == "length") {
      value = value.as<double>() * factor;
    } else {
      scale_lengths(value, factor);
    }
  }
}

/// Flow style for the short sequences and maps of the muscle file (one line an obstacle or point).
void flow_leaves(YAML::Node node, int depth) {
  if (node.IsMap() && depth >= 2) node.SetStyle(YAML::EmitterStyle::Flow);
  if (node.IsSequence() && depth >= 3) node.SetStyle(YAML::EmitterStyle::Flow);
  if (node.IsMap())
    for (auto it = node.begin(); it != node.end(); ++it) flow_leaves(it->second, depth + 1);
  if (node.IsSequence())
    for (std::size_t i = 0; i < node.size(); ++i) flow_leaves(node[i], depth + 1);
}

}  // namespace

std::string scale_muscle_file(const std::string& path, double factor, const std::string& model_name) {
  YAML::Node root = YAML::Load(read_input_file(path, "muscles"));
  scale_lengths(root, factor);
  if (root["model"]) root["model"] = model_name;
  flow_leaves(root, 0);
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << root;
  return fmt::format("# {} scaled by {} (predyn model scale): path points, obstacle centres, radii and lengths\n",
                     fs::path(path).filename().string(), factor) +
         e.c_str() + "\n";
}

int run_model_scale(const ModelScaleOptions& o, std::ostream& out, std::ostream& err) {
  try {
    ModelScaling s;
    s.height = o.height;
    s.mass = o.mass;
    s.sex = parse_sex(o.sex, "--sex");
    s.reference_height = o.reference_height;
    s.reference_sex = parse_sex(o.reference_sex, "--reference-sex");
    check_model_scaling(s);
    if (o.muscles.empty() != o.muscles_out.empty())
      throw InputError("--muscles", 0, 0, "--muscles and --muscles-out go together");
    const Model model = load_model(o.model);
    check_output_file(o.out);
    std::vector<std::string> outputs{o.out};
    for (const std::string* extra : {&o.muscles_out, &o.summary})
      if (!extra->empty()) {
        check_output_file(*extra);
        outputs.push_back(*extra);
      }
    std::vector<InputFile> inputs{{o.model, "model"}};
    if (!o.muscles.empty()) inputs.push_back({o.muscles, "muscles"});
    check_outputs_are_not_inputs(outputs, inputs);

    ModelScalingReport rep;
    const Model scaled = scale_model(model, s, &rep);
    const std::string description = fmt::format(
        "{} scaled by predyn model scale to a {} of {} m and {} kg (reference: {} m, {} kg, {}): lengths x{:.6f}, "
        "torque limits x{:.6f}",
        model.name, sex_name(s.sex), s.height, s.mass, s.reference_height, rep.reference_mass,
        sex_name(s.reference_sex), rep.length_factor, rep.torque_factor);
    const std::vector<std::string> sources{
        "de Leva P. (1996) Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters. J Biomech "
        "29(9):1223-1230, Table 4 (segment mass fractions and radii of gyration of women and men)",
        "Anderson D.E., Madigan M.L., Nussbaum M.A. (2007) Maximum voluntary joint torque as a function of joint "
        "angle and angular velocity. J Biomech 40(14):3105-3113 (peak torque proportional to body weight x height)",
        fmt::format("scaled from {}", fs::absolute(o.model).lexically_normal().string())};
    const std::string text = model_to_yaml(scaled, description, sources);
    load_model_from_string(text, o.out);  // the written file must pass the same validation
    std::string muscles_text;
    if (!o.muscles.empty()) muscles_text = scale_muscle_file(o.muscles, rep.length_factor, scaled.name);
    write_file_atomically(o.out, text);
    if (!o.muscles_out.empty()) write_file_atomically(o.muscles_out, muscles_text);
    if (!o.summary.empty()) {
      nlohmann::ordered_json j;
      j["status"] = "solved";
      j["model"] = scaled.name;
      j["total_mass_kg"] = scaled.total_mass;
      j["length_factor"] = rep.length_factor;
      j["torque_factor"] = rep.torque_factor;
      j["joints"] = scaled.nq;
      write_file_atomically(o.summary, j.dump(2) + "\n");
    }
    if (!o.quiet)
      out << fmt::format("{}: {} joints, total mass {:.4f} kg, lengths x{:.4f}, torque limits x{:.4f}; wrote {}{}\n",
                         scaled.name, scaled.nq, scaled.total_mass, rep.length_factor, rep.torque_factor, o.out,
                         o.muscles_out.empty() ? "" : " and " + o.muscles_out);
    return 0;
  } catch (const std::exception& e) {
    err << "predyn: error: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace predyn
