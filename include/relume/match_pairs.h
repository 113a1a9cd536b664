// Which photos to match with which: the pair lists of exhaustive and sequential matching, and
// sequential matching's loop-closing pass. Photos are in capture order; each list names a pair
// once, the earlier photo first.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace relume {

using PhotoPairs = std::vector<std::pair<std::string, std::string>>;

// Every pair of photos.
PhotoPairs ExhaustivePairs(const std::vector<std::string>& photos);

// COLMAP's sequential matcher's pairs (SequentialMatching.overlap with quadratic_overlap): each
// photo with the next overlap − 1 and with those 2^i later for i < overlap, which ties a long
// walk together at growing strides.
PhotoPairs SequentialPairs(const std::vector<std::string>& photos, int overlap);

// The loop-closing pairs of sequential matching's second pass: every photo against every k-th
// ("keyframes"; keyframe_every 0: about 15 of them), but for the pairs within `overlap` of each
// other, which the sequential pass has.
PhotoPairs KeyframePairs(const std::vector<std::string>& photos, int overlap, int keyframe_every);

// `first` followed by the pairs of `second` it does not already have, either way round.
PhotoPairs UnionOfPairs(const PhotoPairs& first, const PhotoPairs& second);

}  // namespace relume
