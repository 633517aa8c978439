#include "core/drive/dataset.hpp"

#include <algorithm>

#include "core/util/fs.hpp"
#include "core/util/json_file.hpp"

namespace gd {

namespace fs = std::filesystem;

const char* to_string(TrackSplit s) { return s == TrackSplit::seen ? "seen" : "unseen"; }

bool is_drive_folder(const fs::path& dir) {
  std::error_code ec;
  return fs::is_regular_file(dir / "drive.json", ec);
}

static std::vector<fs::path> list_drive_dirs(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_directory(ec) && is_drive_folder(e.path())) out.push_back(e.path());
  std::sort(out.begin(), out.end(), [](const fs::path& a, const fs::path& b) { return a.filename() < b.filename(); });
  return out;
}

bool is_dataset_folder(const fs::path& dir) {
  std::error_code ec;
  if (fs::is_regular_file(dir / "dataset.json", ec)) return true;
  return fs::is_directory(dir, ec) && !is_drive_folder(dir) && !list_drive_dirs(dir).empty();
}

std::optional<fs::path> dataset_of_drive(const fs::path& drive_dir) {
  fs::path parent = fs::absolute(drive_dir).lexically_normal();
  if (parent.filename().empty()) parent = parent.parent_path();
  parent = parent.parent_path();
  std::error_code ec;
  if (fs::is_regular_file(parent / "dataset.json", ec)) return parent;
  return std::nullopt;
}

static std::vector<std::string> string_list(JsonFile& f, const char* key, Problems& problems) {
  std::vector<std::string> out;
  if (!f.json().contains(key)) return out;
  const auto& v = f.json()[key];
  if (!v.is_array()) {
    problems.error(f.path(), f.line_of(key), key, "expected an array of track names, found " + json_type_name(v));
    return out;
  }
  for (const auto& e : v) {
    if (e.is_string())
      out.push_back(e.get<std::string>());
    else
      problems.error(f.path(), f.line_of(key), key, "expected track names (strings), found " + e.dump());
  }
  return out;
}

// A model path of dataset.json: relative to the dataset and inside it (docs/drive-format.md), so that
// a dataset someone else made cannot point gazedrop at /dev/zero or at files outside it. Paths the
// user gives on the command line are not checked: they are the user's choice.
static std::string inside_path(JsonFile& f, const char* key, Problems& problems) {
  const std::string s = f.string_field(key, false);
  if (s.empty()) return s;
  const fs::path p(s);
  const fs::path normal = p.lexically_normal();
  std::string why;
  if (p.is_absolute() || p.has_root_name() || p.has_root_directory())
    why = "an absolute path";
  else if (!normal.empty() && *normal.begin() == "..")
    why = "a path that leaves the dataset";
  else if (normal.empty() || normal == "." || !normal.has_filename())
    why = "a path that names no file";
  if (why.empty()) return s;
  problems.error(f.path(), f.line_of(key), key,
                 "expected a file path relative to the dataset and inside it, found " + why + " ('" + s + "')");
  return "";
}

Dataset Dataset::open(const fs::path& dir, Problems& problems) {
  Dataset d;
  d.dir_ = dir;
  Problems local;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    local.error(dir.string(), 0, "",
                fs::exists(dir, ec) ? "expected a dataset folder, found a file" : "folder not found");
    problems.append(local);
    throw InputError(local);
  }
  fs::path json_path = dir / "dataset.json";
  if (fs::exists(json_path, ec)) {
    d.meta_.has_file = true;
    JsonFile f = JsonFile::read(json_path, local);
    if (f.ok()) {
      std::string format = f.string_field("format", true);
      if (!format.empty() && format != "gazedrop-dataset/1")
        local.error(f.path(), f.line_of("format"), "format", "expected 'gazedrop-dataset/1', found '" + format + "'");
      d.meta_.seen = string_list(f, "seen", local);
      d.meta_.unseen = string_list(f, "unseen", local);
      d.meta_.model = inside_path(f, "model", local);
      d.meta_.gaze_model = inside_path(f, "gaze_model", local);
      for (const auto& t : d.meta_.seen)
        if (std::find(d.meta_.unseen.begin(), d.meta_.unseen.end(), t) != d.meta_.unseen.end())
          local.error(f.path(), f.line_of("unseen"), "unseen",
                      "expected tracks not also in 'seen', found '" + t + "' in both");
      for (auto it = f.json().begin(); it != f.json().end(); ++it)
        if (it.key() != "format" && it.key() != "seen" && it.key() != "unseen" && it.key() != "model" &&
            it.key() != "gaze_model")
          d.meta_.extra[it.key()] = it.value();
    }
  }
  d.drive_dirs_ = list_drive_dirs(dir);
  if (d.drive_dirs_.empty())
    local.error(dir.string(), 0, "", "expected drive folders (with drive.json) inside, found none");
  problems.append(local);
  if (local.has_errors()) throw InputError(local);
  return d;
}

TrackSplit Dataset::split_of(const std::string& track) const {
  if (!meta_.has_file) return TrackSplit::seen;
  if (std::find(meta_.unseen.begin(), meta_.unseen.end(), track) != meta_.unseen.end()) return TrackSplit::unseen;
  return TrackSplit::seen;
}

std::optional<fs::path> Dataset::model_path() const {
  if (meta_.model.empty()) return std::nullopt;
  return dir_ / meta_.model;
}

std::optional<fs::path> Dataset::gaze_model_path() const {
  if (meta_.gaze_model.empty()) return std::nullopt;
  return dir_ / meta_.gaze_model;
}

nlohmann::ordered_json dataset_json(const DatasetMeta& m) {
  nlohmann::ordered_json j;
  j["format"] = "gazedrop-dataset/1";
  j["seen"] = m.seen;
  j["unseen"] = m.unseen;
  if (!m.model.empty()) j["model"] = m.model;
  if (!m.gaze_model.empty()) j["gaze_model"] = m.gaze_model;
  if (m.extra.is_object())
    for (auto it = m.extra.begin(); it != m.extra.end(); ++it) j[it.key()] = it.value();
  return j;
}

void write_dataset_json(const fs::path& dir, const DatasetMeta& meta) {
  atomic_write_file(dir / "dataset.json", dataset_json(meta).dump(2) + "\n");
}

void set_dataset_model(const fs::path& dataset, const fs::path& model, bool push_history) {
  Problems p;
  DatasetMeta m = Dataset::open(dataset, p).meta();
  if (push_history && !m.model.empty()) {
    nlohmann::json& h = m.extra["model_history"];
    if (!h.is_array()) h = nlohmann::json::array();
    h.push_back(m.model);
  }
  m.model = fs::relative(model, dataset).string();
  m.has_file = true;
  write_dataset_json(dataset, m);
}

std::optional<std::string> revert_dataset_model(const fs::path& dataset) {
  Problems p;
  DatasetMeta m = Dataset::open(dataset, p).meta();
  nlohmann::json& h = m.extra["model_history"];
  if (!h.is_array() || h.empty()) return std::nullopt;
  std::string previous = h.back().get<std::string>();
  h.erase(h.size() - 1);
  if (h.empty()) m.extra.erase("model_history");
  m.model = previous;
  write_dataset_json(dataset, m);
  return previous;
}

}  // namespace gd
