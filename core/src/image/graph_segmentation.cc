#include "otsv/image/graph_segmentation.h"

#include <opencv2/imgproc.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace otsv::image {
namespace {

struct Edge {
  std::uint32_t key;  // the weight's bits: for floats >= 0 they order as the weights do
  int a, b;
};

// LSD radix sort on the 32-bit keys, three passes of 11, 11 and 10 bits; stable.
void SortByKey(std::vector<Edge>* edges, std::vector<Edge>* scratch) {
  constexpr int kBits[3] = {11, 11, 10};
  scratch->resize(edges->size());
  std::vector<Edge>* from = edges;
  std::vector<Edge>* to = scratch;
  int shift = 0;
  std::vector<std::uint32_t> count;
  for (int bits : kBits) {
    const std::uint32_t buckets = 1u << bits, mask = buckets - 1;
    count.assign(buckets + 1, 0);
    for (const Edge& e : *from) ++count[((e.key >> shift) & mask) + 1];
    for (std::uint32_t i = 1; i <= buckets; ++i) count[i] += count[i - 1];
    for (const Edge& e : *from) (*to)[count[(e.key >> shift) & mask]++] = e;
    std::swap(from, to);
    shift += bits;
  }
  if (from != edges) edges->swap(*from);  // three passes: the result is in scratch
}

// Disjoint sets with union by size and path halving.
class Regions {
 public:
  explicit Regions(int n) : parent_(static_cast<std::size_t>(n)), size_(static_cast<std::size_t>(n), 1) {
    for (int i = 0; i < n; ++i) parent_[static_cast<std::size_t>(i)] = i;
  }
  int Find(int x) {
    while (parent_[static_cast<std::size_t>(x)] != x) {
      int& p = parent_[static_cast<std::size_t>(x)];
      p = parent_[static_cast<std::size_t>(p)];
      x = p;
    }
    return x;
  }
  // Joins two roots; returns the new root.
  int Join(int a, int b) {
    if (size_[static_cast<std::size_t>(a)] < size_[static_cast<std::size_t>(b)]) std::swap(a, b);
    parent_[static_cast<std::size_t>(b)] = a;
    size_[static_cast<std::size_t>(a)] += size_[static_cast<std::size_t>(b)];
    return a;
  }
  int Size(int root) const { return size_[static_cast<std::size_t>(root)]; }

 private:
  std::vector<int> parent_;
  std::vector<int> size_;
};

std::uint32_t KeyOf(float w) {
  std::uint32_t k;
  std::memcpy(&k, &w, sizeof k);
  return k;
}

template <int C>
void BuildEdges(const cv::Mat& smoothed, std::vector<Edge>* edges) {
  const int w = smoothed.cols, h = smoothed.rows;
  edges->clear();
  edges->reserve(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 2);
  auto weight = [](const float* p, const float* q) {
    float s = 0;
    for (int c = 0; c < C; ++c) {
      const float d = p[c] - q[c];
      s += d * d;
    }
    return std::sqrt(s);
  };
  for (int y = 0; y < h; ++y) {
    const float* row = smoothed.ptr<float>(y);
    const float* below = y + 1 < h ? smoothed.ptr<float>(y + 1) : nullptr;
    for (int x = 0; x < w; ++x) {
      const int i = y * w + x;
      const float* p = row + C * x;
      if (x + 1 < w) edges->push_back({KeyOf(weight(p, p + C)), i, i + 1});
      if (below) edges->push_back({KeyOf(weight(p, below + C * x)), i, i + w});
    }
  }
}

float WeightOf(std::uint32_t key) {
  float w;
  std::memcpy(&w, &key, sizeof w);
  return w;
}

}  // namespace

bool GraphSegmentationOptions::Check(std::string* error) const {
  auto fail = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (!(sigma >= 0 && sigma < 100)) return fail("graph segmentation: sigma must be in [0, 100)");
  if (!(k > 0 && std::isfinite(k))) return fail("graph segmentation: k must be positive");
  if (min_size < 0) return fail("graph segmentation: min_size must be >= 0");
  return true;
}

cv::Mat SegmentGraph(const cv::Mat& image, const GraphSegmentationOptions& options, int* regions) {
  std::string error;
  if (!options.Check(&error)) throw std::invalid_argument(error);
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    throw std::invalid_argument("graph segmentation: the image must be 8-bit with 1 or 3 channels");
  }
  cv::Mat smoothed;
  image.convertTo(smoothed, CV_MAKETYPE(CV_32F, image.channels()));
  if (options.sigma > 0) cv::GaussianBlur(smoothed, smoothed, cv::Size(0, 0), options.sigma, options.sigma);

  std::vector<Edge> edges, scratch;
  if (image.channels() == 3) {
    BuildEdges<3>(smoothed, &edges);
  } else {
    BuildEdges<1>(smoothed, &edges);
  }
  SortByKey(&edges, &scratch);

  const int n = image.rows * image.cols;
  Regions sets(n);
  // Int(C) + k / |C| per root: the threshold an edge must not exceed to join C.
  std::vector<float> threshold(static_cast<std::size_t>(n), static_cast<float>(options.k));
  const float k = static_cast<float>(options.k);
  for (const Edge& e : edges) {
    const int a = sets.Find(e.a), b = sets.Find(e.b);
    if (a == b) continue;
    const float w = WeightOf(e.key);
    if (w <= threshold[static_cast<std::size_t>(a)] && w <= threshold[static_cast<std::size_t>(b)]) {
      const int r = sets.Join(a, b);
      threshold[static_cast<std::size_t>(r)] = w + k / static_cast<float>(sets.Size(r));
    }
  }
  if (options.min_size > 1) {
    for (const Edge& e : edges) {
      const int a = sets.Find(e.a), b = sets.Find(e.b);
      if (a != b && (sets.Size(a) < options.min_size || sets.Size(b) < options.min_size)) sets.Join(a, b);
    }
  }

  cv::Mat labels(image.size(), CV_32S);
  std::vector<int> id(static_cast<std::size_t>(n), -1);
  int next = 0;
  int* out = labels.ptr<int>();
  for (int i = 0; i < n; ++i) {
    int& l = id[static_cast<std::size_t>(sets.Find(i))];
    if (l < 0) l = next++;
    out[i] = l;
  }
  if (regions) *regions = next;
  return labels;
}

}  // namespace otsv::image
