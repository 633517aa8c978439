#include "core/nn/model_file.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "core/nn/check.hpp"
#include "core/util/format.hpp"
#include "core/util/fs.hpp"
#include "core/util/hash.hpp"
#include "core/util/json_parse.hpp"
#include "core/util/problem.hpp"

namespace gd::nn {

static_assert(std::endian::native == std::endian::little, "the model file stores little-endian values");

namespace {

void put_u32(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void put_u64(std::string& s, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
std::uint32_t get_u32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(static_cast<unsigned char>(s[at + i])) << (8 * i);
  return v;
}
std::uint64_t get_u64(const std::string& s, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(s[at + i])) << (8 * i);
  return v;
}
std::size_t padding_to(std::size_t at, std::size_t alignment) { return (alignment - at % alignment) % alignment; }

std::string hex_bytes(const std::string& s, std::size_t n) {
  static const char* digits = "0123456789ABCDEF";
  std::string out;
  for (std::size_t i = 0; i < n && i < s.size(); ++i) {
    auto b = static_cast<unsigned char>(s[i]);
    if (!out.empty()) out += ' ';
    out += digits[b >> 4];
    out += digits[b & 15];
  }
  return out;
}

std::string hex32(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08X", v);
  return buf;
}

}  // namespace

std::string shape_str(const std::vector<std::int64_t>& shape) {
  std::string s = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? "," : "") + std::to_string(shape[i]);
  return s + "]";
}

std::string encode_model_file(const nlohmann::json& header, std::span<const TensorRef> tensors) {
  GD_CHECK(header.is_object() && !header.contains("tensors"), "the model header is an object without \"tensors\"");
  nlohmann::json full = header;
  nlohmann::json table = nlohmann::json::array();
  std::size_t blob = 0;
  for (const auto& t : tensors) {
    std::size_t count = 1;
    for (auto d : t.shape) {
      GD_CHECK(d > 0, "tensor dims must be positive");
      count *= static_cast<std::size_t>(d);
    }
    GD_CHECK(t.values != nullptr, "tensor without values");
    table.push_back({{"name", t.name},
                     {"dtype", "float32"},
                     {"shape", t.shape},
                     {"offset", blob},
                     {"bytes", count * sizeof(float)}});
    blob += count * sizeof(float);
    blob += padding_to(blob, model_blob_alignment);
  }
  full["tensors"] = std::move(table);
  const std::string json = full.dump(1) + "\n";

  std::string out;
  const std::size_t blob_start =
      model_fixed_header_bytes + json.size() + padding_to(model_fixed_header_bytes + json.size(), model_blob_alignment);
  out.reserve(blob_start + blob + 4);
  out.append(reinterpret_cast<const char*>(model_magic), sizeof model_magic);
  put_u32(out, model_format_version);
  put_u32(out, static_cast<std::uint32_t>(json.size()));
  put_u64(out, blob);
  out += json;
  out.resize(blob_start, '\0');
  std::size_t at = 0;
  for (const auto& t : tensors) {
    std::size_t count = 1;
    for (auto d : t.shape) count *= static_cast<std::size_t>(d);
    out.append(reinterpret_cast<const char*>(t.values), count * sizeof(float));
    at += count * sizeof(float);
    std::size_t pad = padding_to(at, model_blob_alignment);
    out.append(pad, '\0');
    at += pad;
  }
  put_u32(out, crc32(out.data(), out.size()));
  return out;
}

void write_model_file(const std::filesystem::path& path, const nlohmann::json& header,
                      std::span<const TensorRef> tensors) {
  atomic_write_file(path, encode_model_file(header, tensors));
}

namespace {

// Checks 1-3 of docs/model-format.md on the first bytes `head` of a file of `file_size` bytes: the
// magic, the version and the sizes. Returns the blob start S. Every sum is bounded before it is
// formed, so no size in the file can wrap around.
std::uint64_t check_fixed_header(const std::string& head, std::uint64_t file_size, const std::string& p) {
  auto refuse = [&](const std::string& field, const std::string& message) { throw InputError(p, 0, field, message); };
  const std::string magic_hex = hex_bytes(std::string(reinterpret_cast<const char*>(model_magic), 8), 8);
  // 1. magic
  if (head.size() < sizeof model_magic || std::memcmp(head.data(), model_magic, sizeof model_magic) != 0) {
    if (head.empty()) refuse("magic", "expected a gazedrop model file (magic " + magic_hex + "), found an empty file");
    refuse("magic", "expected " + magic_hex + " (a gazedrop model file), found " + hex_bytes(head, 8));
  }
  // 2. version
  if (head.size() < 12)
    refuse("size", "expected at least " + std::to_string(model_fixed_header_bytes + 4) + " bytes, found " +
                       std::to_string(file_size) + ": the file is truncated");
  const std::uint32_t version = get_u32(head, 8);
  if (version != model_format_version)
    refuse("version", "expected format version " + std::to_string(model_format_version) + ", found " +
                          std::to_string(version) +
                          (version > model_format_version ? " (written by a newer gazedrop?)" : ""));
  // 3. sizes
  if (head.size() < model_fixed_header_bytes || file_size < model_fixed_header_bytes + 4)
    refuse("size", "expected at least " + std::to_string(model_fixed_header_bytes + 4) + " bytes, found " +
                       std::to_string(file_size) + ": the file is truncated");
  const std::uint64_t header_len = get_u32(head, 12), blob_len = get_u64(head, 16);
  if (header_len > model_max_header_bytes)
    refuse("size", "expected a JSON header of at most " + std::to_string(model_max_header_bytes) + " bytes, found " +
                       std::to_string(header_len) + ": the file is corrupted");
  if (blob_len > model_max_file_bytes)
    refuse("size", "expected a tensor blob of at most " + std::to_string(model_max_file_bytes) + " bytes, found " +
                       std::to_string(blob_len) + ": the file is corrupted");
  const std::uint64_t blob_start =
      model_fixed_header_bytes + header_len + padding_to(model_fixed_header_bytes + header_len, model_blob_alignment);
  const std::uint64_t expected = blob_start + blob_len + 4;  // both terms bounded above: no wrap-around
  if (file_size != expected)
    refuse("size", "expected " + std::to_string(expected) + " bytes (24 fixed + " + std::to_string(header_len) +
                       " header + " + std::to_string(blob_start - model_fixed_header_bytes - header_len) +
                       " padding + " + std::to_string(blob_len) + " tensor data + 4 CRC32), found " +
                       std::to_string(file_size) +
                       (file_size < expected ? ": the file is truncated" : ": trailing bytes after the CRC32"));
  return blob_start;
}

}  // namespace

std::string read_model_file_bytes(const std::filesystem::path& path) {
  InputFile f = InputFile::open(path);
  // The fixed header first: a foreign or huge file is refused before the rest is read.
  std::string bytes = f.read(model_fixed_header_bytes);
  check_fixed_header(bytes, f.size(), path.string());
  bytes += f.read(static_cast<std::size_t>(f.size() - bytes.size()));
  if (bytes.size() != f.size())
    throw InputError(path.string(), 0, "size",
                     "expected " + std::to_string(f.size()) + " bytes, found " + std::to_string(bytes.size()) +
                         ": the file shrank while read");
  return bytes;
}

ModelFile ModelFile::read(const std::filesystem::path& path) {
  return parse(read_model_file_bytes(path), path.string());
}

ModelFile ModelFile::parse(std::string bytes, std::string display_path) {
  const std::string& p = display_path;
  auto refuse = [&](const std::string& field, const std::string& message) { throw InputError(p, 0, field, message); };
  // 1.-3. magic, version, sizes
  const std::uint64_t blob_start = check_fixed_header(bytes.substr(0, model_fixed_header_bytes), bytes.size(), p);
  const std::uint64_t header_len = get_u32(bytes, 12), blob_len = get_u64(bytes, 16);
  // 4. CRC32 of everything before the trailer
  const std::uint32_t stored = get_u32(bytes, bytes.size() - 4);
  const std::uint32_t computed = gd::crc32(bytes.data(), bytes.size() - 4);
  if (stored != computed)
    refuse("crc32", "expected " + hex32(stored) + " (stored in the trailer), found " + hex32(computed) +
                        " (computed over bytes 0.." + std::to_string(bytes.size() - 5) + "): the file is corrupted");
  // 5. the JSON header
  nlohmann::json header;
  try {
    header = parse_json(std::string_view(bytes).substr(model_fixed_header_bytes, header_len), p, 1);
  } catch (const InputError& e) {
    // The line is within the JSON header; the field is the header's key.
    const Problem& q = e.problems().items().front();
    const std::string where = "line " + std::to_string(q.line) + ": " + (q.field.empty() ? "" : q.field + ": ");
    const std::string syntax = "expected valid JSON, found ";
    if (q.message.rfind(syntax, 0) == 0)
      refuse("header", "expected a JSON object, found invalid JSON (" + where + q.message.substr(syntax.size()) + ")");
    refuse("header", where + q.message);
  }
  if (!header.is_object()) refuse("header", "expected a JSON object, found " + std::string(header.type_name()));
  // 6. the tensor table
  if (!header.contains("tensors") || !header["tensors"].is_array())
    refuse("tensors", "expected an array of tensor entries in the header, found " +
                          std::string(header.contains("tensors") ? header["tensors"].type_name() : "nothing"));
  ModelFile f;
  std::size_t previous_end = 0;
  const auto& table = header["tensors"];
  for (std::size_t i = 0; i < table.size(); ++i) {
    const auto& e = table[i];
    const std::string field = "tensors[" + std::to_string(i) + "]";
    if (!e.is_object()) refuse(field, "expected an object, found " + std::string(e.type_name()));
    StoredTensor t;
    if (!e.contains("name") || !e["name"].is_string() || e["name"].get<std::string>().empty())
      refuse(field + ".name", "expected a non-empty string");
    t.name = e["name"].get<std::string>();
    const std::string tf = "tensor '" + t.name + "'";
    if (f.find(t.name)) refuse(tf, "expected unique tensor names, found this name twice");
    if (!e.contains("dtype") || e["dtype"] != "float32")
      refuse(tf + ": dtype", "expected \"float32\", found " + (e.contains("dtype") ? e["dtype"].dump() : "nothing"));
    if (!e.contains("shape") || !e["shape"].is_array() || e["shape"].empty())
      refuse(tf + ": shape", "expected a non-empty array of positive integers");
    t.count = 1;
    for (const auto& d : e["shape"]) {
      if (!d.is_number_integer() || d.get<std::int64_t>() <= 0 || d.get<std::int64_t>() > (std::int64_t(1) << 32))
        refuse(tf + ": shape", "expected positive integers, found " + e["shape"].dump());
      t.shape.push_back(d.get<std::int64_t>());
      // count <= blob_len <= 2^31 and each dimension <= 2^32 keep the product far from wrapping.
      t.count *= static_cast<std::size_t>(d.get<std::int64_t>());
      if (t.count > blob_len / sizeof(float))
        refuse(tf + ": shape", "expected a shape that fits the tensor data, found " + e["shape"].dump());
    }
    for (const char* key : {"offset", "bytes"})
      if (!e.contains(key) || !e[key].is_number_unsigned())
        refuse(tf + ": " + key,
               "expected a non-negative integer, found " + (e.contains(key) ? e[key].dump() : "nothing"));
    t.offset = e["offset"].get<std::size_t>();
    const std::size_t nbytes = e["bytes"].get<std::size_t>();
    if (nbytes != t.count * sizeof(float))
      refuse(tf + ": bytes", "expected " + std::to_string(t.count * sizeof(float)) + " (4 x the elements of shape " +
                                 shape_str(t.shape) + "), found " + std::to_string(nbytes));
    if (t.offset % 4 != 0) refuse(tf + ": offset", "expected a multiple of 4, found " + std::to_string(t.offset));
    if (t.offset < previous_end)
      refuse(tf + ": offset", "expected tensors in increasing, non-overlapping order (>= " +
                                  std::to_string(previous_end) + "), found " + std::to_string(t.offset));
    // Never form offset + bytes before both are known to be inside the blob: it could wrap around.
    if (t.offset > blob_len || nbytes > blob_len - t.offset)
      refuse(tf + ": offset", "expected the tensor inside the " + std::to_string(blob_len) +
                                  "-byte tensor data, found " + std::to_string(nbytes) + " bytes at offset " +
                                  std::to_string(t.offset));
    previous_end = t.offset + nbytes;
    // A trained network never holds NaN or infinity: such a file is the result of a failed run.
    for (std::size_t k = 0; k < t.count; ++k) {
      float v;
      std::memcpy(&v, bytes.data() + blob_start + t.offset + k * sizeof(float), sizeof v);
      if (!std::isfinite(v))
        refuse(tf, "expected finite float32 values, found " + shortest(v) + " at element " + std::to_string(k));
    }
    f.tensors_.push_back(std::move(t));
  }
  header.erase("tensors");
  f.header_ = std::move(header);
  f.path_ = std::move(display_path);
  f.bytes_ = std::move(bytes);
  f.blob_start_ = static_cast<std::size_t>(blob_start);
  f.crc32_ = stored;
  return f;
}

const StoredTensor* ModelFile::find(std::string_view name) const {
  for (const auto& t : tensors_)
    if (t.name == name) return &t;
  return nullptr;
}

void ModelFile::copy_values(const StoredTensor& t, float* dst) const {
  std::memcpy(dst, bytes_.data() + blob_start_ + t.offset, t.count * sizeof(float));
}

}  // namespace gd::nn
