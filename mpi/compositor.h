// The deep compositor of thesis 4.1 as pure functions over per-rank fragment lists: screen
// regions, the send buffer each rank packs, and the compositing a region's owner does with what
// it receives. The MPI exchange (exchange.h) only moves these buffers; tests run the whole
// scheme with virtual ranks in one process.
#pragma once

#include "renderer/frame.h"

#include <functional>

namespace sm {

// Rows [first_row[r], first_row[r + 1]) of the image belong to region r. With one rank it owns
// the whole image; with N > 1, rank 0 only displays, and workers 1..N-1 own a band each.
struct Regions {
    uint width = 0, height = 0;
    std::vector<uint> first_row;  // ranks + 1 entries; rank 0's band is empty when ranks > 1

    uint ranks() const { return uint(first_row.size()) - 1; }
    uint64_t first_pixel(uint rank) const { return uint64_t(first_row[rank]) * width; }
    uint64_t pixel_count(uint rank) const { return uint64_t(first_row[rank + 1] - first_row[rank]) * width; }
};

Regions make_regions(uint width, uint height, uint ranks);

// Step 1: one rank's fragments compacted into one buffer in pixel order, which is destination
// order because regions are bands of rows; counts are per pixel over the whole image.
struct SendBuffer {
    std::vector<uint> counts;            // per pixel
    std::vector<Fragment> fragments;     // pixel by pixel
    std::vector<uint64_t> per_destination;  // fragments bound for each rank
};

SendBuffer pack(const FragmentLists& lists, const Regions& regions);

// Step 4 on the owner of a region of `pixels` pixels, with what it received as it arrives:
// counts[r * pixels + j] fragments from rank r for the region's pixel j, stored rank by rank and
// within a rank pixel by pixel. Returns the region's premultiplied RGBA, each pixel's fragments
// from all ranks composited front to back in depth order; equal depths go by rank, then by their
// order in that rank's list; up to the opacity termination (composite_pixel).
// composite_on_device (renderer/vk/lists.h) is its device twin.
std::vector<glm::vec4> composite_region(uint senders, uint64_t pixels, const std::vector<uint>& counts,
                                        const std::vector<Fragment>& fragments, float termination);
using RegionCompositor = std::function<std::vector<glm::vec4>(uint senders, uint64_t pixels, const std::vector<uint>& counts,
                                                              const std::vector<Fragment>& fragments)>;

// The whole scheme with every rank in this process: pack, exchange, composite, gather; up to the
// termination the lists share.
std::vector<glm::vec4> deep_composite(const std::vector<FragmentLists>& per_rank, const Regions& regions);

// What a single-fragment compositor (IceT) keeps of a rank's lists: per pixel, one fragment, its
// fragments composited in depth order at the depth of the nearest. Deep-compositing the flattened
// lists of every rank blends ranks in the order of those depths: wrong when clusters interlock,
// kept to show by how much.
FragmentLists flatten(const FragmentLists& lists);

// flatten() on every rank, then deep_composite().
std::vector<glm::vec4> single_fragment_composite(const std::vector<FragmentLists>& per_rank);

}  // namespace sm
