#pragma once
/// @file view_command.hpp
/// `predyn view RESULT_DIR [--out FILE.html] [--video FILE.mp4]`: one self-contained HTML page that
/// plays back a result folder in a browser (docs/viewer.md). The page holds its data (JSON), the
/// viewer's JavaScript and three.js, so it opens from the local disk with no server and no network.
///
/// The folder's kind is read from the files in it:
///   walk       summary.json with a "gait" report + solution.csv (predyn walk)
///   solve      summary.json naming "model_file" + solution.csv with q_<joint> columns (predyn solve,
///              predyn hand grasp: then grasp.json adds the object, contact forces and τ/τmax)
///   cloth      garment.pvd + bodies.pvd + frames/*.vtu + steps.csv (predyn cloth)
///   muscles    lengths.csv + paths.csv + skeleton.csv (predyn muscles; --motion adds the segments
///              and the wrap objects, checked against skeleton.csv)
/// Every kinematic quantity is computed here with the body model (segment poses, joint centres,
/// named points, centre of mass), so the page only draws.

#include <optional>
#include <ostream>
#include <string>

namespace predyn {

struct ViewCommandOptions {
  std::string result_dir;
  std::string out_file;    ///< default RESULT_DIR/viewer.html
  std::string video_file;  ///< when set: also an MP4 of the playback (headless Chromium + ffmpeg)
  std::string model;       ///< overrides the model the folder names (walk, solve, muscles)
  std::string muscles;     ///< muscles: the action-line file (default dynamics/models/muscles_134.yaml)
  std::string motion;      ///< muscles: the motion the folder was computed from
  double video_fps = 30.0;
  bool quiet = false;
};

/// The page for `options.result_dir`, as text. Throws InputError (file:line:column: what) on an
/// incomplete folder, a model that does not fit the folder's columns, or a number that is not finite.
std::string build_viewer_page(const ViewCommandOptions& options);

/// Writes the page (atomically: all or nothing) and, with --video, the MP4.
/// @return 0 on success, 1 when the video could not be made (the page is written), 2 on bad input
///         (one line `predyn: error: file:line:column: ...` on `err`, nothing written).
int run_view(const ViewCommandOptions& options, std::ostream& out, std::ostream& err);

}  // namespace predyn
