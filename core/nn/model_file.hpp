// The gazedrop model file container (docs/model-format.md): magic, format version, a JSON header, named
// float32 tensors as one blob, CRC32 trailer. It holds a driving model set (two PilotNets) or a gaze
// network; what the tensors mean is the header's business (driving_model.hpp checks a driving model,
// gaze_model.hpp a gaze network, both through model_reader.hpp).
// Writing is atomic (temporary file, fsync, rename, fsync of the folder). Reading checks the magic, the
// version, the sizes, the CRC32, the JSON and the tensor table, in that order, and refuses a file that
// fails any of them with an InputError naming the file and the check.
#pragma once
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace gd::nn {

inline constexpr std::uint32_t model_format_version = 1;
inline constexpr unsigned char model_magic[8] = {0x89, 'G', 'D', 'M', 0x0D, 0x0A, 0x1A, 0x0A};
inline constexpr std::size_t model_fixed_header_bytes = 24;  // magic, version, header length, blob length
inline constexpr std::size_t model_blob_alignment = 64;
// Limits of a file gazedrop reads (docs/model-format.md): far above any network it trains.
inline constexpr std::uint64_t model_max_header_bytes = 16u << 20;             // 16 MiB of JSON
inline constexpr std::uint64_t model_max_file_bytes = std::uint64_t(2) << 30;  // 2 GiB of tensor data

// A tensor to write: values are float32, C order, shape as stored (e.g. torch's (Cout,Cin,KH,KW)).
struct TensorRef {
  std::string name;
  std::vector<std::int64_t> shape;
  const float* values = nullptr;
};

// A shape as messages print it: "[24,1,5,5]".
std::string shape_str(const std::vector<std::int64_t>& shape);

// A tensor of a file that was read: where its values are in the blob.
struct StoredTensor {
  std::string name;
  std::vector<std::int64_t> shape;
  std::size_t offset = 0;  // bytes from the blob start
  std::size_t count = 0;   // floats
};

// The file's bytes for `header` (a JSON object without a "tensors" key; the writer adds the tensor
// table) and the tensors, in the given order.
std::string encode_model_file(const nlohmann::json& header, std::span<const TensorRef> tensors);
// encode_model_file + atomic_write_file. Throws IoError.
void write_model_file(const std::filesystem::path& path, const nlohmann::json& header,
                      std::span<const TensorRef> tensors);

// The bytes of a model file, read only after its magic, version and sizes were checked (a foreign,
// huge or never-ending file is refused having read 24 bytes); no more than the header says. Throws
// InputError. For the file's identity and ModelFile::parse.
std::string read_model_file_bytes(const std::filesystem::path& path);

class ModelFile {
 public:
  // Reads and checks a file; throws InputError (file not found, or the first failed check).
  static ModelFile read(const std::filesystem::path& path);
  // Checks bytes that came from `display_path`.
  static ModelFile parse(std::string bytes, std::string display_path);

  const std::string& path() const { return path_; }
  // The JSON header without its "tensors" table.
  const nlohmann::json& header() const { return header_; }
  const std::vector<StoredTensor>& tensors() const { return tensors_; }
  const StoredTensor* find(std::string_view name) const;
  // Copies the tensor's values (count floats) to dst.
  void copy_values(const StoredTensor& t, float* dst) const;
  std::uint32_t crc32() const { return crc32_; }

 private:
  std::string path_, bytes_;
  nlohmann::json header_;
  std::vector<StoredTensor> tensors_;
  std::size_t blob_start_ = 0;
  std::uint32_t crc32_ = 0;
};

}  // namespace gd::nn
