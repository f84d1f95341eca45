#include "mpi/compositor.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace sm {

Regions make_regions(uint width, uint height, uint ranks) {
    if (ranks < 1) throw std::invalid_argument("make_regions: at least one rank is needed");
    Regions r;
    r.width = width;
    r.height = height;
    r.first_row.assign(ranks + 1, 0);
    if (ranks == 1) {
        r.first_row[1] = height;
        return r;
    }
    uint workers = ranks - 1;
    for (uint w = 0; w <= workers; ++w) r.first_row[1 + w] = uint(uint64_t(w) * height / workers);
    return r;
}

SendBuffer pack(const FragmentLists& lists, const Regions& regions) {
    SendBuffer b;
    b.counts = lists.counts;
    b.fragments.reserve(lists.total());
    for (size_t p = 0; p < lists.counts.size(); ++p)
        b.fragments.insert(b.fragments.end(), lists.fragments.begin() + lists.offsets[p],
                           lists.fragments.begin() + lists.offsets[p] + lists.counts[p]);
    b.per_destination.assign(regions.ranks(), 0);
    for (uint d = 0; d < regions.ranks(); ++d)
        for (uint64_t p = regions.first_pixel(d); p < regions.first_pixel(d) + regions.pixel_count(d); ++p)
            b.per_destination[d] += b.counts[p];
    return b;
}

std::vector<glm::vec4> composite_region(uint senders, uint64_t pixels, const std::vector<uint>& counts,
                                        const std::vector<Fragment>& fragments, float termination) {
    if (counts.size() != uint64_t(senders) * pixels) throw std::invalid_argument("composite_region: counts are not senders x pixels");
    std::vector<uint64_t> start(senders, 0);  // where each sender's fragments begin
    for (uint r = 1; r < senders; ++r)
        start[r] = start[r - 1] + std::accumulate(counts.begin() + (r - 1) * pixels, counts.begin() + r * pixels, uint64_t(0));
    std::vector<glm::vec4> image(pixels, glm::vec4(0.0f));
    std::vector<Fragment> list;
    for (uint64_t j = 0; j < pixels; ++j) {
        list.clear();
        for (uint r = 0; r < senders; ++r) {
            uint n = counts[r * pixels + j];
            list.insert(list.end(), fragments.begin() + start[r], fragments.begin() + start[r] + n);
            start[r] += n;
        }
        image[j] = composite_pixel(list, termination);
    }
    return image;
}

std::vector<glm::vec4> deep_composite(const std::vector<FragmentLists>& per_rank, const Regions& regions) {
    const float termination = per_rank.empty() ? 1.0f : per_rank[0].termination;
    std::vector<SendBuffer> sent;
    for (const FragmentLists& l : per_rank) {
        if (l.termination != termination) throw std::invalid_argument("deep_composite: the ranks' lists stop at different opacities");
        sent.push_back(pack(l, regions));
    }
    std::vector<glm::vec4> image(size_t(regions.width) * regions.height, glm::vec4(0.0f));
    for (uint d = 0; d < regions.ranks(); ++d) {
        // What every rank sends region d: its counts for d's pixels and the fragments behind them.
        std::vector<uint> counts;
        std::vector<Fragment> fragments;
        uint64_t first = regions.first_pixel(d), n = regions.pixel_count(d);
        for (const SendBuffer& b : sent) {
            uint64_t before = std::accumulate(b.counts.begin(), b.counts.begin() + first, uint64_t(0));
            counts.insert(counts.end(), b.counts.begin() + first, b.counts.begin() + first + n);
            fragments.insert(fragments.end(), b.fragments.begin() + before, b.fragments.begin() + before + b.per_destination[d]);
        }
        std::vector<glm::vec4> region = composite_region(uint(sent.size()), n, counts, fragments, termination);
        std::copy(region.begin(), region.end(), image.begin() + first);
    }
    return image;
}

FragmentLists flatten(const FragmentLists& lists) {
    std::vector<glm::vec4> colour = composite(lists);
    FragmentLists flat;
    flat.width = lists.width;
    flat.height = lists.height;
    flat.termination = lists.termination;
    flat.counts.assign(lists.counts.size(), 0);
    flat.offsets.assign(lists.counts.size(), 0);
    for (size_t p = 0; p < lists.counts.size(); ++p) {
        flat.offsets[p] = uint(flat.fragments.size());
        if (lists.counts[p] == 0) continue;
        float nearest = INFINITY;
        for (uint k = 0; k < lists.counts[p]; ++k) nearest = std::min(nearest, lists.fragments[lists.offsets[p] + k].depth);
        flat.fragments.push_back(Fragment{colour[p], nearest});
        flat.counts[p] = 1;
    }
    return flat;
}

std::vector<glm::vec4> single_fragment_composite(const std::vector<FragmentLists>& per_rank) {
    if (per_rank.empty()) return {};
    std::vector<FragmentLists> flat;
    for (const FragmentLists& l : per_rank) flat.push_back(flatten(l));
    return deep_composite(flat, make_regions(per_rank[0].width, per_rank[0].height, 1));
}

}  // namespace sm
