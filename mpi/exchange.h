// The only code that moves data between ranks. Everything here is a collective over
// MPI_COMM_WORLD unless it says otherwise: every rank calls it, in the same order.
#pragma once

#include "mpi/compositor.h"
#include "renderer/frame.h"

#include <algorithm>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

namespace sm {

// MPI for the lifetime of one command; a single process without mpirun is a job of one rank.
class MpiJob {
public:
    MpiJob(int* argc, char*** argv);
    ~MpiJob();
    MpiJob(const MpiJob&) = delete;
    MpiJob& operator=(const MpiJob&) = delete;
    int rank = 0, size = 1;
    int local_rank = 0;  // among the ranks on this rank's node (MPI_COMM_TYPE_SHARED)
    std::string host;    // this rank's node
    bool threads = false;  // MPI may be called from a thread other than main's, one at a time
};

// Not a collective: prints "shellmarch: rank R of N: MESSAGE" and ends every rank of the job with
// exit status `code`, whatever collective the others wait in.
[[noreturn]] void abort_job(const MpiJob& job, int code, const std::string& message);

// From rank 0 to every rank.
void broadcast_bytes(void* data, uint64_t bytes);
template <class T>
void broadcast(std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    uint64_t n = v.size();
    broadcast_bytes(&n, sizeof n);
    v.resize(n);
    broadcast_bytes(v.data(), n * sizeof(T));
}

// Rank 0's text, on every rank.
inline void broadcast_text(std::string& text) {
    std::vector<char> bytes(text.begin(), text.end());
    broadcast(bytes);
    text.assign(bytes.begin(), bytes.end());
}

// Rank 0's value, on every rank.
template <class T>
void broadcast_value(T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    broadcast_bytes(&value, sizeof value);
}

// The smallest range[0] and the largest range[1] over every rank.
void reduce_range(double range[2]);

void barrier();

// Every rank's `bytes` bytes, rank by rank, on rank 0; empty elsewhere.
std::vector<uint8_t> gather_bytes(const void* data, uint64_t bytes);
template <class T>
std::vector<T> gather(const T& mine) {
    static_assert(std::is_trivially_copyable_v<T>);
    std::vector<uint8_t> all = gather_bytes(&mine, sizeof(T));
    std::vector<T> v(all.size() / sizeof(T));
    std::copy(all.begin(), all.end(), reinterpret_cast<uint8_t*>(v.data()));
    return v;
}

// Into a NUL-terminated field of a struct that ranks gather, cut to fit.
template <size_t N>
void copy_text(const std::string& text, char (&to)[N]) {
    size_t n = std::min(text.size(), N - 1);
    std::copy(text.begin(), text.begin() + n, to);
    to[n] = '\0';
}

// Not collectives: bytes from this rank to `to`, and from `from` to this rank, in the order sent.
void send_bytes(int to, const std::vector<uint8_t>& bytes);
std::vector<uint8_t> receive_bytes(int from);

// Each rank's per-pixel counts, rank by rank, on rank 0; empty elsewhere. For --heatmap.
std::vector<std::vector<uint>> gather_counts(const MpiJob& job, const std::vector<uint>& counts);

struct ExchangeStats {
    double exchange_ms = 0.0;   // steps 1-3: packing and both all-to-alls
    double composite_ms = 0.0;  // step 4: this rank's region
    double gather_ms = 0.0;     // step 5
    uint64_t bytes_sent = 0;    // counts and fragments this rank sent to other ranks
};

// Thesis 4.1, steps 1-5, for this rank's lists, step 4 by `composite` (composite_region, or its
// device twin): returns the image on rank 0, empty elsewhere.
std::vector<glm::vec4> deep_composite(const MpiJob& job, const FragmentLists& mine, const Regions& regions,
                                      const RegionCompositor& composite, ExchangeStats* stats);

}  // namespace sm
