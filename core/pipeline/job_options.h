#pragma once
//! The options of one job, as the request JSON (proto/schemas/options.schema.json) describes them.

#include <map>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "common/result.h"
#include "io/scene.h"
#include "mesh/attribute_seams.h"
#include "metrics/metrics.h"
#include "pack/pack.h"
#include "param/param.h"
#include "segment/segment.h"

namespace unfold {

//! When the quality gate splits a flattened chart for distortion (flips and overlaps always split it).
struct GateOptions {
  double max_stretch = 1.25;  //!< "max_stretch": charts with a higher L2 stretch are split (>= 1)
  //! "max_chart_aspect": flattened charts whose minimum-area UV box is longer than this times its width are
  //! cut across their length before packing (split_long_chart.h); 0 never cuts.
  double max_chart_aspect = 8.0;
  //! "merge_charts": small flattened charts are merged into a neighbour when the union still passes the gate
  //! (merge_charts.h).
  bool merge_charts = true;
};

//! Which primitives share one atlas (their charts packed together, one texel density across them).
enum class AtlasScope {
  primitive,  //!< every primitive has its own atlas
  mesh,       //!< the primitives of one glTF mesh share one
  file,       //!< every primitive of the file shares one (lightmaps)
};

struct JobOptions {
  MethodOptions method = BffOptions{};  //!< "method": how charts are flattened
  SegmentOptions segment;                //!< "segmentation", "hard_angle", "max_charts"
  SeamKinds seams;                       //!< "seams": input seams that always become chart boundaries
  GateOptions gate;                      //!< "max_stretch", "max_chart_aspect", "merge_charts"
  PackOptions pack;                      //!< "resolution", "padding", "texels_per_unit", "pages", ...
  AtlasScope atlas = AtlasScope::primitive;  //!< "atlas"
  WriteOptions output;                   //!< "uv_set" ("auto" or an index), "format" ("glb" | "gltf")
};

//! Parses a JSON object of options; unknown keys and out-of-range values are invalid_argument errors whose
//! message names the key.
Result<JobOptions> parse_job_options(const nlohmann::json& object);

//! The same from string key/value pairs (URL query parameters, CLI flags): values are converted to the
//! types the schema gives each key, then parsed as above.
Result<JobOptions> parse_job_options(const std::map<std::string, std::string>& pairs);

//! The canonical JSON of the options (every field, defaults filled in): stored with a job and hashed.
nlohmann::json to_json(const JobOptions& options);

}  // namespace unfold
