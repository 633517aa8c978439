// Reading a model file's JSON header and tensors with every problem recorded (file, field, what was
// expected and what was found), so that a damaged file is reported whole and then refused at once.
// Shared by the driving model and the gaze model readers: the checks of the parts they have in common
// (the input spec, the training block, layer lists, tensors) are written here once.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/nn/input_spec.hpp"
#include "core/nn/model_file.hpp"
#include "core/nn/parameters.hpp"
#include "core/util/problem.hpp"

namespace gd::nn {

// What a model kind requires of its header's "input" beyond the types of its fields
// (docs/model-format.md).
struct InputSpecRules {
  bool whole_frame = false;  // the crop is the whole frame (else any band 0 <= top < bottom <= 1, ...)
  bool check_size = true;    // width x height x channels are the defaults' (the architecture's input)
  bool gaze_map = false;     // reads input.gaze_map (the stored gaze map's size: driving models)
};

// The header's free-form records: "training" without its two hashes, the hashes, "metrics", "extra".
struct TrainingRecord {
  std::string data_hash, label_hash;
  nlohmann::json training = nlohmann::json::object();
  nlohmann::json metrics = nlohmann::json::object();
  nlohmann::json extra = nlohmann::json::object();

  // Moves the record into a model's info (DrivingModelInfo, GazeModelInfo: the same five fields).
  template <class Info>
  void move_into(Info& info) && {
    info.data_hash = std::move(data_hash);
    info.label_hash = std::move(label_hash);
    info.training = std::move(training);
    info.metrics = std::move(metrics);
    info.extra = std::move(extra);
  }
};

class ModelReader {
 public:
  using json = nlohmann::json;
  explicit ModelReader(const ModelFile& file) : file_(file) {}

  void error(const std::string& field, const std::string& message) { problems_.error(file_.path(), 0, field, message); }
  // obj[key] when present and of `type` (number_float accepts any number, number_integer only
  // integers); otherwise records a problem (a missing key only when required) and returns nullptr.
  const json* get(const json& obj, const std::string& key, const std::string& field, json::value_t type,
                  const char* expected, bool required);
  std::string string_or(const json& obj, const std::string& key, const std::string& field, const std::string& fallback,
                        bool required = false);
  double number_or(const json& obj, const std::string& key, const std::string& field, double fallback,
                   bool required = false);
  // header["input"] (optional, every field optional but typed) read over `defaults`. Refuses a resize
  // other than INTER_AREA (the only one prepare_image implements), a normalisation rule other than
  // per_image_mean or scale_shift, and what `rules` excludes.
  InputSpec read_input_spec(const json& header, const InputSpec& defaults, const InputSpecRules& rules);
  // header["training"] (optional: data_hash, label_hash and free-form details), "metrics", "extra".
  TrainingRecord read_training(const json& header);
  // arch["layers"] against the expected list: the first difference, or a missing or extra layer.
  void check_layers(const json& arch, const json& expected);
  // Copies "<prefix>/<name>" of the file into each parameter of `arena`, checking shapes; marks the
  // tensors it used in `used` (one flag per file tensor) so that the caller can report extra ones.
  void load_tensors(const std::string& prefix, ParameterArena& arena, std::vector<bool>& used);

  const Problems& problems() const { return problems_; }
  // Throws InputError with every problem recorded so far, if any is an error.
  void throw_if_errors() const;

 private:
  const ModelFile& file_;
  Problems problems_;
};

}  // namespace gd::nn
