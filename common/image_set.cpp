#include "common/image_set.hpp"

#include <zlib.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "common/core/reconstructability.hpp"
#include "common/file_io.hpp"

namespace vantage::record {

namespace {

std::string Exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// PNG by hand over zlib (RFC 2083): the signature, IHDR, one IDAT with the zlib stream of the
// rows (each behind its filter byte), IEND; every chunk closed by the CRC-32 of its type and
// data. libpng's error path is a longjmp or a callback that must not return, neither of which
// mixes well with C++ objects; the format itself is a few dozen lines.
void PutU32(std::string* out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out->push_back(static_cast<char>((v >> s) & 0xff));
}
std::uint32_t GetU32(const std::string& in, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(in[at + i]);
  return v;
}
void PutChunk(std::string* out, const char* type, const std::string& data) {
  PutU32(out, static_cast<std::uint32_t>(data.size()));
  const std::string body = std::string(type, 4) + data;
  out->append(body);
  PutU32(out, static_cast<std::uint32_t>(crc32(0L, reinterpret_cast<const Bytef*>(body.data()),
                                               static_cast<uInt>(body.size()))));
}
constexpr char kSignature[] = "\x89PNG\r\n\x1a\n";

// The filter of a PNG row (type 0–4), undone in place with the row above (`up`, zeros for the
// first row), one byte per pixel.
void Unfilter(int type, unsigned char* row, const unsigned char* up, std::size_t n,
              const std::string& path) {
  for (std::size_t i = 0; i < n; ++i) {
    const int a = i > 0 ? row[i - 1] : 0, b = up[i], c = i > 0 ? up[i - 1] : 0;
    int add = 0;
    switch (type) {
      case 0:
        add = 0;
        break;
      case 1:
        add = a;
        break;
      case 2:
        add = b;
        break;
      case 3:
        add = (a + b) / 2;
        break;
      case 4: {
        const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
        add = (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
        break;
      }
      default:
        throw std::runtime_error(path + ": PNG row filter " + std::to_string(type) +
                                 " is not one of 0-4");
    }
    row[i] = static_cast<unsigned char>(row[i] + add);
  }
}

}  // namespace

void WritePng(const std::string& path, const core::GreyImage& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != static_cast<std::size_t>(image.width) * image.height) {
    throw std::runtime_error(path + ": an image of " + std::to_string(image.width) + " x " +
                             std::to_string(image.height) + " with " +
                             std::to_string(image.pixels.size()) + " pixels");
  }
  std::string raw;
  raw.reserve(static_cast<std::size_t>(image.width + 1) * image.height);
  for (int y = 0; y < image.height; ++y) {
    raw.push_back('\0');  // filter: none
    raw.append(reinterpret_cast<const char*>(image.pixels.data()) +
                   static_cast<std::size_t>(y) * image.width,
               static_cast<std::size_t>(image.width));
  }
  uLongf packed_size = compressBound(static_cast<uLong>(raw.size()));
  std::string packed(packed_size, '\0');
  if (compress2(reinterpret_cast<Bytef*>(packed.data()), &packed_size,
                reinterpret_cast<const Bytef*>(raw.data()), static_cast<uLong>(raw.size()),
                6) != Z_OK) {
    throw std::runtime_error(path + ": zlib could not compress the image");
  }
  packed.resize(packed_size);
  std::string png(kSignature, 8), ihdr;
  PutU32(&ihdr, static_cast<std::uint32_t>(image.width));
  PutU32(&ihdr, static_cast<std::uint32_t>(image.height));
  ihdr += std::string("\x08\x00\x00\x00\x00",
                      5);  // 8 bits, grey, deflate, adaptive filtering, no interlace
  PutChunk(&png, "IHDR", ihdr);
  PutChunk(&png, "IDAT", packed);
  PutChunk(&png, "IEND", "");
  io::WriteFileAtomic(path, png);
}

core::GreyImage ReadPng(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string file = ss.str();
  if (file.size() < 8 || file.compare(0, 8, std::string(kSignature, 8)) != 0) {
    throw std::runtime_error(path + ": not a PNG file");
  }
  core::GreyImage image;
  std::string idat;
  for (std::size_t at = 8; at + 12 <= file.size();) {
    const std::uint32_t len = GetU32(file, at);
    if (at + 12 + static_cast<std::size_t>(len) > file.size())
      throw std::runtime_error(path + ": a PNG chunk runs past the end");
    const std::string type = file.substr(at + 4, 4);
    const std::string data = file.substr(at + 8, len);
    const std::string body = file.substr(at + 4, 4 + static_cast<std::size_t>(len));
    if (GetU32(file, at + 8 + len) !=
        static_cast<std::uint32_t>(crc32(0L, reinterpret_cast<const Bytef*>(body.data()),
                                         static_cast<uInt>(body.size())))) {
      throw std::runtime_error(path + ": the CRC of PNG chunk " + type + " does not match");
    }
    if (type == "IHDR") {
      if (len != 13 || data[8] != 8 || data[9] != 0 || data[12] != 0) {
        throw std::runtime_error(path + ": not an 8-bit grey, non-interlaced PNG");
      }
      image.width = static_cast<int>(GetU32(data, 0));
      image.height = static_cast<int>(GetU32(data, 4));
    } else if (type == "IDAT") {
      idat += data;
    } else if (type == "IEND") {
      break;
    }
    at += 12 + len;
  }
  if (image.width <= 0 || image.height <= 0 || image.width > 1 << 15 || image.height > 1 << 15) {
    throw std::runtime_error(path + ": no image size, or one over 32768 px");
  }
  const std::size_t stride = static_cast<std::size_t>(image.width) + 1;
  uLongf raw_size = static_cast<uLongf>(stride * image.height);
  std::string raw(raw_size, '\0');
  if (uncompress(reinterpret_cast<Bytef*>(raw.data()), &raw_size,
                 reinterpret_cast<const Bytef*>(idat.data()),
                 static_cast<uLong>(idat.size())) != Z_OK ||
      raw_size != stride * image.height) {
    throw std::runtime_error(path + ": the PNG's image data does not inflate to its size");
  }
  image.pixels.resize(static_cast<std::size_t>(image.width) * image.height);
  std::vector<unsigned char> zero(static_cast<std::size_t>(image.width), 0);
  for (int y = 0; y < image.height; ++y) {
    auto* row = reinterpret_cast<unsigned char*>(raw.data()) + y * stride;
    const unsigned char* up =
        y > 0 ? reinterpret_cast<unsigned char*>(raw.data()) + (y - 1) * stride + 1 : zero.data();
    Unfilter(row[0], row + 1, up, static_cast<std::size_t>(image.width), path);
    std::memcpy(image.pixels.data() + static_cast<std::size_t>(y) * image.width, row + 1,
                static_cast<std::size_t>(image.width));
  }
  return image;
}

void WriteSurfacePly(const std::string& path, const std::vector<core::Scene::Point>& points) {
  std::ostringstream out;
  out << "ply\nformat binary_little_endian 1.0\n"
      << "comment vantage: the scene's true surface; kind 0 ground, 1 roof, 2 wall_+x, 3 wall_-x, "
         "4 wall_+y, "
         "5 wall_-y\n"
      << "element vertex " << points.size() << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "property float nx\nproperty float ny\nproperty float nz\n"
      << "property uchar kind\nend_header\n";
  std::string body = out.str();
  auto put = [&](float v) {
    char b[4];
    std::memcpy(b, &v, 4);  // x86-64 and aarch64 are little-endian, the file's order
    body.append(b, 4);
  };
  for (const auto& p : points) {
    for (int k = 0; k < 3; ++k) put(static_cast<float>(p.p[k]));
    for (int k = 0; k < 3; ++k) put(static_cast<float>(p.normal[k]));
    body.push_back(static_cast<char>(p.kind));
  }
  io::WriteFileAtomic(path, body);
}

std::optional<ImageRecord> ParseImageLine(const std::string& line) {
  std::vector<std::string> c;
  std::stringstream ss(line);
  for (std::string cell; std::getline(ss, cell, ',');) c.push_back(cell);
  if (c.size() != 11 || c[0].empty()) return std::nullopt;
  try {
    return ImageRecord{
        c[0],
        std::stoi(c[1]),
        std::stoll(c[2]),
        std::stod(c[3]),
        Eigen::Quaterniond(std::stod(c[4]), std::stod(c[5]), std::stod(c[6]), std::stod(c[7])),
        core::Vec3(std::stod(c[8]), std::stod(c[9]), std::stod(c[10]))};
  } catch (const std::exception&) {  // std::invalid_argument, std::out_of_range
    return std::nullopt;
  }
}

std::string ImageSetWriter::ImageName(int drone, std::int64_t tick) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "d%d_k%07lld.png", drone, static_cast<long long>(tick));
  return buf;
}

ImageSetWriter::ImageSetWriter(const std::string& run_dir, const core::PinholeCamera& camera,
                               bool resume)
    : dir_(run_dir), camera_(camera) {
  std::error_code ec;
  std::filesystem::create_directories(dir_ + "/images", ec);
  if (ec) throw std::runtime_error(dir_ + "/images: cannot be made (" + ec.message() + ")");
  if (resume && std::filesystem::exists(dir_ + "/images.csv")) {
    Resume();
    resumed_ = entries_.size();
    return;
  }
  index_.open(dir_ + "/images.csv", std::ios::trunc);
  if (!index_) throw std::runtime_error(dir_ + "/images.csv: cannot be written");
  index_ << kImageIndexHeader << '\n';
}

void ImageSetWriter::Add(int drone, std::int64_t tick, double t_s, const Eigen::Quaterniond& q,
                         const core::Vec3& t, const core::GreyImage& image) {
  const std::string name = ImageName(drone, tick);
  WritePng(dir_ + "/images/" + name, image);
  index_ << name << ',' << drone << ',' << tick << ',' << Exact(t_s) << ',' << Exact(q.w()) << ','
         << Exact(q.x()) << ',' << Exact(q.y()) << ',' << Exact(q.z()) << ',' << Exact(t.x()) << ','
         << Exact(t.y()) << ',' << Exact(t.z()) << '\n';
  index_.flush();
  if (!index_) throw std::runtime_error(dir_ + "/images.csv: write failed");
  entries_.push_back({name, drone, tick, t_s, q, t});
  have_.insert({drone, tick});
}

bool ImageSetWriter::Has(int drone, std::int64_t tick) const {
  return have_.count({drone, tick}) > 0;
}

void ImageSetWriter::Resume() {
  std::ifstream in(dir_ + "/images.csv");
  std::string line, kept = std::string(kImageIndexHeader) + "\n";
  std::getline(in, line);
  entries_.clear();
  have_.clear();
  while (std::getline(in, line)) {
    // A line the crash cut short, or an image whose PNG never landed, is taken again when it comes.
    const std::optional<ImageRecord> e = ParseImageLine(line);
    if (!e || !std::filesystem::exists(dir_ + "/images/" + e->name)) continue;
    entries_.push_back(*e);
    have_.insert({e->drone, e->tick});
    kept += line + "\n";
  }
  in.close();
  io::WriteFileAtomic(dir_ + "/images.csv", kept);
  index_.open(dir_ + "/images.csv", std::ios::app);
  if (!index_) throw std::runtime_error(dir_ + "/images.csv: cannot be appended to");
}

double ImageSetWriter::Finish(const core::Scene& scene, double truth_spacing_m) {
  std::vector<Entry> sorted = entries_;
  std::sort(sorted.begin(), sorted.end(), [](const Entry& a, const Entry& b) {
    return a.tick != b.tick ? a.tick < b.tick : a.drone < b.drone;
  });
  const std::string sparse = dir_ + "/sparse_known";
  std::error_code ec;
  std::filesystem::create_directories(sparse, ec);
  if (ec) throw std::runtime_error(sparse + ": cannot be made (" + ec.message() + ")");
  std::ostringstream cams;
  cams << "# Camera list with one line of data per camera:\n"
       << "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n# Number of cameras: 1\n"
       << "1 PINHOLE " << camera_.width << ' ' << camera_.height << ' ' << Exact(camera_.fx) << ' '
       << Exact(camera_.fy) << ' ' << Exact(camera_.cx) << ' ' << Exact(camera_.cy) << '\n';
  io::WriteFileAtomic(sparse + "/cameras.txt", cams.str());
  std::ostringstream imgs;
  imgs << "# Image list with two lines of data per image:\n"
       << "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
       << "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
       << "# Number of images: " << sorted.size() << ", the true poses of vantage's simulator\n";
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    const Eigen::Quaterniond& q = sorted[i].q;
    const core::Vec3& t = sorted[i].t;
    imgs << (i + 1) << ' ' << Exact(q.w()) << ' ' << Exact(q.x()) << ' ' << Exact(q.y()) << ' '
         << Exact(q.z()) << ' ' << Exact(t.x()) << ' ' << Exact(t.y()) << ' ' << Exact(t.z())
         << " 1 " << sorted[i].name << "\n\n";
  }
  io::WriteFileAtomic(sparse + "/images.txt", imgs.str());
  io::WriteFileAtomic(
      sparse + "/points3D.txt",
      "# 3D point list with one line of data per point:\n"
      "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
      "# Number of points: 0\n");
  WriteSurfacePly(dir_ + "/truth.ply", scene.SampleSurface(truth_spacing_m));
  // What the views could reconstruct, image by image in (tick, drone) order: the surface every
  // 2 cm, COLMAP's mapper's triangulation angle of 1.5°.
  core::Reconstructability rec(scene, 0.02, 1.5 * 3.14159265358979323846 / 180.0);
  std::ostringstream csv;
  csv << "tick,t_s,images,share";
  for (int k = 0; k < core::kSurfaceKinds; ++k)
    csv << ',' << core::SurfaceName(static_cast<core::SurfaceKind>(k));
  csv << '\n';
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    core::CameraPose pose;
    pose.R = sorted[i].q.toRotationMatrix();
    pose.t = sorted[i].t;
    rec.AddView(camera_, pose);
    if (i + 1 < sorted.size() && sorted[i + 1].tick == sorted[i].tick)
      continue;  // the tick's last image
    csv << sorted[i].tick << ',' << Exact(sorted[i].t_s) << ',' << (i + 1) << ','
        << Exact(rec.Share());
    for (double v : rec.ShareByKind()) csv << ',' << Exact(v);
    csv << '\n';
  }
  io::WriteFileAtomic(dir_ + "/reconstructability.csv", csv.str());
  return rec.Share();
}

}  // namespace vantage::record
