#pragma once

// The VPR-Bench corridor (Milford, IJRR 2013): one indoor corridor driven twice, frames in
// `ref/` and `query/` (111 + 111 fisheye frames, 160x120), and `ground_truth.csv` with the
// header `query_index,matching_ref_indices` and one line per query frame:
// `q,r1 r2 ...` (the ref indices, space-separated, that count as the same place; here
// q-2..q+2 clipped to the sequence, so the two drives are frame-aligned).
// Indices are 0-based positions in the sorted ref/ and query/ listings.
//
// Errors (InputError "FILE:LINE: why"): a wrong header, a line without exactly two
// comma-separated fields, a non-integer index, query indices not 0, 1, 2, ... in order,
// a ref index outside the ref listing, fewer or more lines than query frames, an empty
// ref/ or query/ folder. An empty ref list is valid (a query with no true match, which
// VPR-Bench allows), though this data set has none. ground_truth_new.npy holds the same
// and is not read.

#include <filesystem>
#include <vector>

namespace otsv::datasets {

struct VprCorridor {
  std::vector<std::filesystem::path> ref_images;    // ref/, sorted by name
  std::vector<std::filesystem::path> query_images;  // query/, sorted by name
  // matching_refs[q]: indices into ref_images that are correct matches for query q.
  std::vector<std::vector<int>> matching_refs;
};

// `dir` holds ref/, query/ and ground_truth.csv.
VprCorridor ReadVprCorridor(const std::filesystem::path& dir);

}  // namespace otsv::datasets
