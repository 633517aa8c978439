// The model file (docs/model-format.md): a round trip keeps every tensor and header field; the bytes
// follow the documented layout (read here by the document, not by the reader); and every kind of bad
// file is refused with an InputError that names the file and the check that failed.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <cstring>
#include <fstream>

#include "core/nn/driving_model.hpp"
#include "core/nn/model_file.hpp"
#include "core/util/fs.hpp"
#include "core/util/hash.hpp"
#include "tests/support/temp_dir.hpp"

using namespace gd::nn;
using gd::InputError;
using nlohmann::json;

namespace {

std::string slurp(const std::filesystem::path& p) { return gd::read_file(p); }
void spit(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}
std::uint32_t u32_at(const std::string& s, std::size_t at) {
  std::uint32_t v;
  std::memcpy(&v, s.data() + at, 4);
  return v;
}
void put_u32_at(std::string& s, std::size_t at, std::uint32_t v) { std::memcpy(s.data() + at, &v, 4); }

// A container assembled from its parts exactly as docs/model-format.md describes (independent of the
// writer), so that tests can build files whose table lies but whose CRC is right.
std::string raw_model_file(const std::string& header_json, const std::string& blob, std::uint32_t version = 1) {
  std::string out("\x89GDM\r\n\x1a\n", 8);
  out.resize(24);
  put_u32_at(out, 8, version);
  put_u32_at(out, 12, static_cast<std::uint32_t>(header_json.size()));
  const std::uint64_t b = blob.size();
  std::memcpy(out.data() + 16, &b, 8);
  out += header_json;
  out.resize((out.size() + 63) / 64 * 64, '\0');
  out += blob;
  std::string crc(4, '\0');
  put_u32_at(crc, 0, gd::crc32(out.data(), out.size()));
  return out + crc;
}

void fix_crc(std::string& bytes) { put_u32_at(bytes, bytes.size() - 4, gd::crc32(bytes.data(), bytes.size() - 4)); }

DrivingModelInfo sample_driving_info() {
  DrivingModelInfo info;
  info.variant = DropoutVariant::estimated;
  info.dp = 0.7f;
  info.input.crop_top = 0.4;
  info.follow = {NetworkStatus::trained, 1234, "10 epochs"};
  info.overtake = {NetworkStatus::trained, 321, ""};
  info.data_hash = "0123456789abcdef";
  info.label_hash = "fedcba9876543210";
  info.training = {{"epochs", 10}, {"seed", 3}};
  info.metrics = {{"val_mse", 1.25}, {"val_mae", 0.8}};
  info.extra = {{"note", "test"}};
  return info;
}

// Expects the file to be refused, naming the file and containing every one of `parts`.
void expect_refused(const std::filesystem::path& p, std::initializer_list<std::string> parts) {
  ThreadPool pool(1);
  try {
    load_driving_model(p, pool);
    ADD_FAILURE() << "accepted " << p;
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(p.string()), std::string::npos) << what;
    for (const auto& part : parts)
      EXPECT_NE(what.find(part), std::string::npos) << "missing '" << part << "' in: " << what;
  }
}

class ModelFileTest : public ::testing::Test {
 protected:
  ModelFileTest() : follow(pool, 1), overtake(pool, 2) {}
  std::filesystem::path saved() {
    auto p = dir / "model.gdm";
    save_driving_model(p, sample_driving_info(), follow, &overtake);
    return p;
  }
  std::vector<TensorRef> refs(const PilotNet& net, const std::string& prefix) {
    std::vector<TensorRef> out;
    const auto& a = net.parameters();
    for (std::size_t i = 0; i < a.entries().size(); ++i)
      out.push_back({prefix + "/" + a.entries()[i].name,
                     std::vector<std::int64_t>(a.entries()[i].dims.begin(), a.entries()[i].dims.end()),
                     a.value({static_cast<int>(i)})});
    return out;
  }
  std::filesystem::path with(const json& header, const std::vector<TensorRef>& tensors, const std::string& name) {
    auto p = dir / name;
    write_model_file(p, header, tensors);
    return p;
  }
  std::vector<TensorRef> both() {
    auto t = refs(follow, "follow");
    auto o = refs(overtake, "overtake");
    t.insert(t.end(), o.begin(), o.end());
    return t;
  }

  // The 24 fixed bytes of a valid file.
  std::string good_head() { return slurp(saved()).substr(0, 24); }

  gd::test::TempDir dir;
  ThreadPool pool{1};
  PilotNet follow, overtake;
};

TEST_F(ModelFileTest, RoundTripKeepsEveryTensorAndHeaderField) {
  auto p = saved();
  ThreadPool pool2(2);
  gd::Problems warnings;
  DrivingModel m = load_driving_model(p, pool2, &warnings);
  EXPECT_TRUE(warnings.empty());
  ASSERT_TRUE(m.follow && m.overtake);
  auto same = [](const PilotNet& a, const PilotNet& b) {
    return std::equal(a.parameters().values().begin(), a.parameters().values().end(), b.parameters().values().begin());
  };
  EXPECT_TRUE(same(*m.follow, follow));
  EXPECT_TRUE(same(*m.overtake, overtake));
  EXPECT_FALSE(same(*m.follow, overtake));
  EXPECT_EQ(&m.network_for(true), m.overtake.get());
  EXPECT_EQ(&m.network_for(false), m.follow.get());
  const DrivingModelInfo want = sample_driving_info();
  EXPECT_EQ(m.info.variant, want.variant);
  EXPECT_FLOAT_EQ(m.info.dp, want.dp);
  EXPECT_DOUBLE_EQ(m.info.input.crop_top, 0.4);
  EXPECT_EQ(m.info.input.width, 200);
  EXPECT_EQ(m.info.follow.status, NetworkStatus::trained);
  EXPECT_EQ(m.info.follow.frames, 1234);
  EXPECT_EQ(m.info.follow.note, "10 epochs");
  EXPECT_EQ(m.info.overtake.frames, 321);
  EXPECT_EQ(m.info.data_hash, want.data_hash);
  EXPECT_EQ(m.info.label_hash, want.label_hash);
  EXPECT_EQ(m.info.training, want.training);
  EXPECT_EQ(m.info.metrics, want.metrics);
  EXPECT_EQ(m.info.extra, want.extra);
  // The loaded network computes what the saved one computes.
  std::vector<float> img(13200, 0.1f), k1(31 * 98, 0.5f), k2(14 * 47, 0.5f);
  PilotNetBatch b{
      {img.data(), PilotNet::input_shape}, {k1.data(), PilotNet::keep1_shape}, {k2.data(), PilotNet::keep2_shape}};
  float a = follow.predict(b).data[0];
  EXPECT_EQ(m.follow->predict(b).data[0], a);
}

TEST_F(ModelFileTest, NotTrainedOvertakeIsStoredWithoutTensorsAndFollowServes) {
  DrivingModelInfo info = sample_driving_info();
  info.overtake = {NetworkStatus::not_trained, 12, "12 frames < 200"};
  auto p = dir / "m.gdm";
  save_driving_model(p, info, follow, nullptr);
  ModelFile f = ModelFile::read(p);
  EXPECT_EQ(f.tensors().size(), 18u);
  for (const auto& t : f.tensors()) EXPECT_EQ(t.name.rfind("follow/", 0), 0u) << t.name;
  gd::Problems warnings;
  DrivingModel m = load_driving_model(p, pool, &warnings);
  EXPECT_FALSE(m.overtake);
  EXPECT_TRUE(m.overtake_served_by_follow());
  EXPECT_EQ(&m.network_for(true), m.follow.get());
  ASSERT_EQ(warnings.warning_count(), 1u);
  EXPECT_NE(warnings.str().find("the follow network serves overtake frames"), std::string::npos) << warnings.str();
  EXPECT_NE(warnings.str().find("12 frames < 200"), std::string::npos);
}

TEST_F(ModelFileTest, BytesFollowTheDocumentedLayout) {
  auto p = saved();
  const std::string s = slurp(p);
  ASSERT_GE(s.size(), 28u);
  EXPECT_EQ(s.substr(0, 8), std::string("\x89GDM\r\n\x1a\n", 8));
  EXPECT_EQ(u32_at(s, 8), 1u);
  const std::uint32_t h = u32_at(s, 12);
  std::uint64_t b;
  std::memcpy(&b, s.data() + 16, 8);
  const std::size_t blob_start = (24 + h + 63) / 64 * 64;
  EXPECT_EQ(s.size(), blob_start + b + 4);
  for (std::size_t i = 24 + h; i < blob_start; ++i) EXPECT_EQ(s[i], '\0');
  EXPECT_EQ(u32_at(s, s.size() - 4), gd::crc32(s.data(), s.size() - 4));
  json header = json::parse(s.substr(24, h));
  EXPECT_EQ(header["kind"], "driving");
  EXPECT_EQ(header["format"], "gazedrop-model");
  EXPECT_EQ(header["architecture"], PilotNet::architecture());
  EXPECT_EQ(header["dropout"]["variant"], "estimated");
  EXPECT_EQ(header["dropout"]["dp"], 0.7);
  EXPECT_EQ(header["networks"]["overtake"]["status"], "trained");
  EXPECT_EQ(header["training"]["data_hash"], "0123456789abcdef");
  ASSERT_EQ(header["tensors"].size(), 36u);
  std::size_t floats = 0;
  for (const auto& t : header["tensors"]) {
    EXPECT_EQ(t["dtype"], "float32");
    EXPECT_EQ(t["offset"].get<std::size_t>() % 64, 0u);
    std::size_t count = 1;
    for (auto d : t["shape"]) count *= d.get<std::size_t>();
    EXPECT_EQ(t["bytes"].get<std::size_t>(), 4 * count);
    floats += count;
  }
  EXPECT_EQ(floats, 2 * 251019u);
  // The first tensor's values are follow's conv1.weight, little-endian float32.
  const auto& t0 = header["tensors"][0];
  EXPECT_EQ(t0["name"], "follow/conv1.weight");
  std::vector<float> v(600);
  std::memcpy(v.data(), s.data() + blob_start + t0["offset"].get<std::size_t>(), 2400);
  EXPECT_TRUE(std::equal(v.begin(), v.end(), follow.parameters().values().begin()));
}

TEST_F(ModelFileTest, MissingEmptyAndForeignFilesAreRefused) {
  expect_refused(dir / "nope.gdm", {"file not found"});
  spit(dir / "empty.gdm", "");
  expect_refused(dir / "empty.gdm", {"magic: expected a gazedrop model file", "empty file"});
  spit(dir / "text.gdm", "{\"kind\": \"driving\"}\n");
  expect_refused(dir / "text.gdm", {"magic: expected 89 47 44 4D 0D 0A 1A 0A", "found 7B 22 6B"});
}

TEST_F(ModelFileTest, WrongVersionIsRefused) {
  std::string s = slurp(saved());
  put_u32_at(s, 8, 2);
  spit(dir / "v2.gdm", s);
  expect_refused(dir / "v2.gdm", {"version: expected format version 1, found 2"});
}

TEST_F(ModelFileTest, TruncatedAndOverlongFilesAreRefused) {
  const std::string s = slurp(saved());
  const std::uint32_t h = u32_at(s, 12);
  for (std::size_t keep : {std::size_t{10}, std::size_t{20}, std::size_t{24 + h / 2}, s.size() / 2, s.size() - 1}) {
    spit(dir / "cut.gdm", s.substr(0, keep));
    expect_refused(dir / "cut.gdm", {"size: expected", "found " + std::to_string(keep), "truncated"});
  }
  spit(dir / "long.gdm", s + "xx");
  expect_refused(dir / "long.gdm", {"size: expected " + std::to_string(s.size()) + " bytes", "trailing bytes"});
}

TEST_F(ModelFileTest, CorruptedBytesFailTheCrc) {
  const std::string s = slurp(saved());
  const std::uint32_t h = u32_at(s, 12);
  for (std::size_t at : {std::size_t{24 + 10}, std::size_t{24 + h + 100}, s.size() - 100}) {
    std::string c = s;
    c[at] = static_cast<char>(c[at] ^ 0x10);
    spit(dir / "bad.gdm", c);
    expect_refused(dir / "bad.gdm", {"crc32: expected 0x", "the file is corrupted"});
  }
}

TEST_F(ModelFileTest, InconsistentTensorTablesAreRefused) {
  const std::string good = slurp(saved());
  const std::uint32_t h = u32_at(good, 12);
  const std::size_t blob_start = (24 + h + 63) / 64 * 64;
  const std::string blob = good.substr(blob_start, good.size() - 4 - blob_start);
  json header = json::parse(good.substr(24, h));
  auto variant = [&](const std::string& name, const std::function<void(json&)>& edit) {
    json j = header;
    edit(j);
    auto p = dir / name;
    spit(p, raw_model_file(j.dump(), blob));
    return p;
  };
  spit(dir / "notjson.gdm", raw_model_file("{\"kind\": ", blob));
  expect_refused(dir / "notjson.gdm", {"header: expected a JSON object, found invalid JSON"});
  expect_refused(variant("bytes.gdm", [](json& j) { j["tensors"][0]["bytes"] = 2404; }),
                 {"tensor 'follow/conv1.weight': bytes: expected 2400", "found 2404"});
  expect_refused(variant("outside.gdm", [&](json& j) { j["tensors"][35]["offset"] = blob.size(); }),
                 {"tensor 'overtake/fc4.bias'", "offset", "inside the"});
  expect_refused(variant("overlap.gdm", [](json& j) { j["tensors"][1]["offset"] = 64; }),
                 {"tensor 'follow/conv1.bias': offset", "non-overlapping"});
  expect_refused(variant("dtype.gdm", [](json& j) { j["tensors"][2]["dtype"] = "float16"; }),
                 {"tensor 'follow/conv2.weight': dtype: expected \"float32\""});
  expect_refused(variant("notable.gdm", [](json& j) { j.erase("tensors"); }), {"tensors: expected an array"});
  expect_refused(variant("dup.gdm", [](json& j) { j["tensors"][1]["name"] = "follow/conv1.weight"; }),
                 {"tensor 'follow/conv1.weight'", "unique"});
}

TEST_F(ModelFileTest, NonFiniteValuesAreRefused) {
  std::string s = slurp(saved());
  const std::size_t blob_start = (24 + u32_at(s, 12) + 63) / 64 * 64;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(s.data() + blob_start + 4 * 7, &nan, 4);  // follow/conv1.weight element 7
  fix_crc(s);
  spit(dir / "nan.gdm", s);
  expect_refused(dir / "nan.gdm",
                 {"tensor 'follow/conv1.weight'", "expected finite float32 values, found nan at element 7"});
}

TEST_F(ModelFileTest, HeaderThatDoesNotDescribeADrivingModelIsRefused) {
  const json h = driving_model_header(sample_driving_info());
  auto edited = [&](const std::string& name, const std::function<void(json&)>& edit) {
    json j = h;
    edit(j);
    return with(j, both(), name);
  };
  expect_refused(edited("gaze.gdm", [](json& j) { j["kind"] = "gaze"; }),
                 {"kind: expected \"driving\"", "found \"gaze\""});
  expect_refused(edited("nokind.gdm", [](json& j) { j.erase("kind"); }), {"kind: expected a string, found nothing"});
  expect_refused(edited("arch.gdm", [](json& j) { j["architecture"]["name"] = "pilotnet-rgb"; }),
                 {"architecture.name: expected \"pilotnet-gray\", found \"pilotnet-rgb\""});
  expect_refused(edited("layer.gdm", [](json& j) { j["architecture"]["layers"][6]["kernel"] = 3; }),
                 {"architecture.layers[6]: expected", "\"kernel\":5", "\"kernel\":3"});
  expect_refused(edited("fewer.gdm", [](json& j) { j["architecture"]["layers"].erase(19); }),
                 {"architecture.layers[19]", "too few layers"});
  expect_refused(edited("dropout.gdm",
                        [](json& j) {
                          j["dropout"]["variant"] = "gazey";
                          j["dropout"]["dp"] = 1.5;
                        }),
                 {"dropout.variant: expected \"uniform\", \"real\", \"estimated\" or \"blob\", found \"gazey\"",
                  "dropout.dp: expected a number in [0, 1], found 1.5"});
  expect_refused(edited("size.gdm", [](json& j) { j["input"]["width"] = 320; }), {"input: expected width 200"});
  // Only INTER_AREA is implemented: another interpolation is refused, not silently replaced.
  expect_refused(edited("linear.gdm", [](json& j) { j["input"]["resize"] = "INTER_LINEAR"; }),
                 {"input.resize: expected \"INTER_AREA\", found \"INTER_LINEAR\""});
  expect_refused(edited("banana.gdm", [](json& j) { j["input"]["resize"] = "banana"; }),
                 {"input.resize: expected \"INTER_AREA\", found \"banana\""});
  expect_refused(edited("follow.gdm", [](json& j) { j["networks"]["follow"]["status"] = "not_trained"; }),
                 {"networks.follow.status"});
  expect_refused(
      edited("status.gdm", [](json& j) { j["networks"]["overtake"]["status"] = "done"; }),
      {"networks.overtake.status: expected \"trained\", \"initialised\" or \"not_trained\", found \"done\""});
}

TEST_F(ModelFileTest, BlobsThatDoNotMatchTheArchitectureAreRefused) {
  const json h = driving_model_header(sample_driving_info());
  {
    auto t = both();
    t.erase(t.begin() + 5);  // follow/conv3.bias
    expect_refused(with(h, t, "missing.gdm"),
                   {"tensor 'follow/conv3.bias': expected a tensor of shape [48], found nothing"});
  }
  {
    auto t = both();
    t[10].shape = {100, 1151};  // follow/fc1.weight, with bytes that agree with the wrong shape
    expect_refused(with(h, t, "shape.gdm"),
                   {"tensor 'follow/fc1.weight': shape: expected [100,1152], found [100,1151]"});
  }
  {
    auto t = both();
    t.push_back({"follow/conv6.weight", {2, 2}, t[0].values});
    expect_refused(with(h, t, "extra.gdm"), {"tensor 'follow/conv6.weight'", "found an extra tensor"});
  }
  {
    json j = h;
    j["networks"]["overtake"]["status"] = "not_trained";
    expect_refused(with(j, both(), "overtake.gdm"),
                   {"tensor 'overtake/conv1.weight'", "networks.overtake.status is \"not_trained\""});
  }
  {
    auto t = refs(follow, "follow");  // overtake marked trained but absent
    expect_refused(with(h, t, "noovertake.gdm"),
                   {"tensor 'overtake/conv1.weight': expected a tensor of shape [24,1,5,5]"});
  }
}

TEST_F(ModelFileTest, WritesAreAtomicReplacements) {
  auto p = saved();
  const std::string first = slurp(p);
  DrivingModelInfo info = sample_driving_info();
  info.metrics = {{"val_mse", 0.5}};
  save_driving_model(p, info, follow, &overtake);
  EXPECT_NE(slurp(p), first);
  int files = 0;
  for (auto& e : std::filesystem::directory_iterator(dir.path())) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1);  // no temporary left behind
  EXPECT_THROW(save_driving_model(dir / "no" / "such" / "dir.gdm", info, follow, &overtake), gd::IoError);
}

// A tensor offset near 2^64 passed `offset + bytes > blob_len` by wrap-around: 2^64 - 8064 read far
// outside the buffer (ASan: heap-buffer-overflow in ModelFile::parse) and 2^64 - 4 loaded silently
// with weights shifted by 4 bytes. Every such check is now `offset > len || bytes > len - offset`.
TEST_F(ModelFileTest, TensorOffsetsNearTwoToThe64AreRefused) {
  const std::string good = slurp(saved());
  const std::uint32_t h = u32_at(good, 12);
  const std::size_t blob_start = (24 + h + 63) / 64 * 64;
  const std::string blob = good.substr(blob_start, good.size() - 4 - blob_start);
  const json header = json::parse(good.substr(24, h));
  for (const std::uint64_t offset :
       {std::uint64_t(18446744073709551612ull), std::uint64_t(18446744073709551615ull - 8063)}) {
    json j = header;
    ASSERT_EQ(j["tensors"][2]["name"], "follow/conv2.weight");
    j["tensors"][2]["offset"] = offset;
    spit(dir / "wrap.gdm", raw_model_file(j.dump(), blob));
    expect_refused(dir / "wrap.gdm", {"tensor 'follow/conv2.weight': offset: expected the tensor inside the",
                                      "at offset " + std::to_string(offset)});
  }
}

// The JSON header goes through the shared parser: duplicate keys and deep nesting are refused.
TEST_F(ModelFileTest, HeaderWithDuplicateKeysOrDeepNestingIsRefused) {
  const std::string good = slurp(saved());
  const std::uint32_t h = u32_at(good, 12);
  const std::size_t blob_start = (24 + h + 63) / 64 * 64;
  const std::string blob = good.substr(blob_start, good.size() - 4 - blob_start);
  std::string text = good.substr(24, h);
  std::string dup = text;
  dup.insert(dup.find('{') + 1, "\n \"kind\": \"gaze\",");
  spit(dir / "dup.gdm", raw_model_file(dup, blob));
  expect_refused(dir / "dup.gdm", {"header: line", "kind: expected each key once in an object, found 'kind' again"});
  std::string deep = text;
  deep.insert(deep.find('{') + 1, "\n \"deep\": " + std::string(100000, '[') + std::string(100000, ']') + ",");
  spit(dir / "deep.gdm", raw_model_file(deep, blob));
  expect_refused(dir / "deep.gdm", {"header: line 2: deep: expected JSON nested at most 32 levels deep"});
}

// `--model /dev/zero` grew without bound and a FIFO blocked forever; a 3 GiB sparse file was read
// whole before its magic was checked. Now only regular files are opened, and the 24-byte fixed header
// is checked before anything else is read.
TEST_F(ModelFileTest, NeverEndingAndHugeFilesAreRefusedBeforeTheyAreRead) {
  expect_refused("/dev/zero", {"expected a regular file, found a character device"});
  ASSERT_EQ(::mkfifo((dir / "fifo.gdm").c_str(), 0644), 0);
  expect_refused(dir / "fifo.gdm", {"expected a regular file, found a FIFO"});
  EXPECT_THROW(read_model_file_bytes(dir / "fifo.gdm"), InputError);

  const auto sparse = [&](const std::string& name, const std::string& head) {
    spit(dir / name, head);
    std::filesystem::resize_file(dir / name, std::uint64_t(3) << 30);
    return dir / name;
  };
  std::string fixed = good_head();
  const auto t0 = std::chrono::steady_clock::now();
  expect_refused(sparse("foreign.gdm", "not a model"), {"magic: expected 89 47 44 4D"});
  expect_refused(sparse("claims.gdm", fixed), {"size: expected", "found 3221225472"});
  EXPECT_THROW(read_model_file_bytes(dir / "claims.gdm"), InputError);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 0.5);
}

}  // namespace
