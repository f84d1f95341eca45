#include "mpi/exchange.h"

#include "renderer/mesh/dataset.h"

#include <mpi.h>

#include <chrono>
#include <climits>
#include <cstdio>
#include <numeric>

namespace sm {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// MPI counts and displacements are ints: a frame that needs more is refused, not truncated.
int checked_int(uint64_t n, const char* what) {
    if (n > uint64_t(INT_MAX))
        throw InputError(std::string("the frame is too large to exchange: ") + std::to_string(n) + " " + what +
                         " in one message (MPI takes up to 2^31 - 1); use a smaller --size or fewer fragments per pixel");
    return int(n);
}

MPI_Datatype contiguous_floats(int n) {
    MPI_Datatype t;
    MPI_Type_contiguous(n, MPI_FLOAT, &t);
    MPI_Type_commit(&t);
    return t;
}

}  // namespace

MpiJob::MpiJob(int* argc, char*** argv) {
    // The viewer's rank 0 talks to the others from its render thread, never from two at once.
    int provided = MPI_THREAD_SINGLE;
    MPI_Init_thread(argc, argv, MPI_THREAD_SERIALIZED, &provided);
    threads = provided >= MPI_THREAD_SERIALIZED;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    // The ranks that share this rank's memory are those of its node, whatever launched them.
    MPI_Comm node;
    MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank, MPI_INFO_NULL, &node);
    MPI_Comm_rank(node, &local_rank);
    MPI_Comm_free(&node);
    char name[MPI_MAX_PROCESSOR_NAME];
    int length = 0;
    MPI_Get_processor_name(name, &length);
    host.assign(name, size_t(length));
}

MpiJob::~MpiJob() { MPI_Finalize(); }

void abort_job(const MpiJob& job, int code, const std::string& message) {
    std::fprintf(stderr, "shellmarch: rank %d of %d: %s\n", job.rank, job.size, message.c_str());
    std::fflush(stderr);
    MPI_Abort(MPI_COMM_WORLD, code);
    std::_Exit(code);  // MPI_Abort does not return; this only satisfies [[noreturn]]
}

void broadcast_bytes(void* data, uint64_t bytes) {
    auto* p = static_cast<char*>(data);
    while (bytes > 0) {
        int chunk = int(std::min<uint64_t>(bytes, INT_MAX));
        MPI_Bcast(p, chunk, MPI_BYTE, 0, MPI_COMM_WORLD);
        p += chunk;
        bytes -= uint64_t(chunk);
    }
}

void reduce_range(double range[2]) {
    double lo = range[0], hi = range[1];
    MPI_Allreduce(&lo, &range[0], 1, MPI_DOUBLE, MPI_MIN, MPI_COMM_WORLD);
    MPI_Allreduce(&hi, &range[1], 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
}

void barrier() { MPI_Barrier(MPI_COMM_WORLD); }

std::vector<uint8_t> gather_bytes(const void* data, uint64_t bytes) {
    int rank = 0, size = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    int n = checked_int(bytes, "bytes");
    std::vector<uint8_t> all(rank == 0 ? size_t(size) * bytes : 0);
    MPI_Gather(data, n, MPI_BYTE, all.data(), n, MPI_BYTE, 0, MPI_COMM_WORLD);
    return all;
}

void send_bytes(int to, const std::vector<uint8_t>& bytes) {
    uint64_t n = bytes.size();
    MPI_Send(&n, 1, MPI_UINT64_T, to, 1, MPI_COMM_WORLD);
    for (uint64_t at = 0; at < n; at += INT_MAX)
        MPI_Send(bytes.data() + at, int(std::min<uint64_t>(n - at, INT_MAX)), MPI_BYTE, to, 1, MPI_COMM_WORLD);
}

std::vector<uint8_t> receive_bytes(int from) {
    uint64_t n = 0;
    MPI_Recv(&n, 1, MPI_UINT64_T, from, 1, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    std::vector<uint8_t> bytes(n);
    for (uint64_t at = 0; at < n; at += INT_MAX)
        MPI_Recv(bytes.data() + at, int(std::min<uint64_t>(n - at, INT_MAX)), MPI_BYTE, from, 1, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    return bytes;
}

std::vector<std::vector<uint>> gather_counts(const MpiJob& job, const std::vector<uint>& counts) {
    int n = checked_int(counts.size(), "pixels");
    std::vector<uint> all(job.rank == 0 ? size_t(job.size) * counts.size() : 0);
    MPI_Gather(counts.data(), n, MPI_UNSIGNED, all.data(), n, MPI_UNSIGNED, 0, MPI_COMM_WORLD);
    std::vector<std::vector<uint>> per_rank;
    if (job.rank == 0)
        for (int r = 0; r < job.size; ++r)
            per_rank.emplace_back(all.begin() + ptrdiff_t(r) * n, all.begin() + ptrdiff_t(r + 1) * n);
    return per_rank;
}

std::vector<glm::vec4> deep_composite(const MpiJob& job, const FragmentLists& mine, const Regions& regions,
                                      const RegionCompositor& composite, ExchangeStats* stats) {
    static_assert(sizeof(Fragment) == 5 * sizeof(float) && sizeof(glm::vec4) == 4 * sizeof(float));
    if (regions.ranks() != uint(job.size)) throw std::logic_error("deep_composite: the regions are not the job's");
    const uint me = uint(job.rank), ranks = uint(job.size);
    MPI_Datatype fragment_type = contiguous_floats(5), rgba_type = contiguous_floats(4);
    ExchangeStats s;
    auto t0 = Clock::now();

    // Step 1: one buffer in destination order.
    SendBuffer b = pack(mine, regions);
    checked_int(b.counts.size(), "pixels");
    checked_int(b.fragments.size(), "fragments");

    // Step 2: each destination gets this rank's counts for its own pixels.
    std::vector<int> send_n(ranks), send_at(ranks), recv_n(ranks), recv_at(ranks);
    const int mine_pixels = checked_int(regions.pixel_count(me), "pixels");
    for (uint d = 0; d < ranks; ++d) {
        send_n[d] = int(regions.pixel_count(d));
        send_at[d] = int(regions.first_pixel(d));
        recv_n[d] = mine_pixels;
        recv_at[d] = int(d) * mine_pixels;
    }
    std::vector<uint> received_counts(size_t(ranks) * size_t(mine_pixels));
    checked_int(received_counts.size(), "counts");
    MPI_Alltoallv(b.counts.data(), send_n.data(), send_at.data(), MPI_UNSIGNED, received_counts.data(), recv_n.data(),
                  recv_at.data(), MPI_UNSIGNED, MPI_COMM_WORLD);
    for (uint d = 0; d < ranks; ++d)
        if (d != me) s.bytes_sent += regions.pixel_count(d) * sizeof(uint);

    // Step 3: the received counts say how many fragments come from each rank.
    uint64_t at = 0, received = 0;
    for (uint r = 0; r < ranks; ++r) {
        uint64_t n = std::accumulate(received_counts.begin() + ptrdiff_t(r) * mine_pixels,
                                     received_counts.begin() + ptrdiff_t(r + 1) * mine_pixels, uint64_t(0));
        recv_n[r] = checked_int(n, "fragments");
        recv_at[r] = checked_int(received, "fragments");
        received += n;
    }
    checked_int(received, "fragments");
    for (uint d = 0; d < ranks; ++d) {
        send_n[d] = int(b.per_destination[d]);
        send_at[d] = int(at);
        at += b.per_destination[d];
        if (d != me) s.bytes_sent += b.per_destination[d] * sizeof(Fragment);
    }
    std::vector<Fragment> incoming(received);
    MPI_Alltoallv(b.fragments.data(), send_n.data(), send_at.data(), fragment_type, incoming.data(), recv_n.data(),
                  recv_at.data(), fragment_type, MPI_COMM_WORLD);
    s.exchange_ms = ms_since(t0);

    // Step 4: this rank's region, from every rank's fragments.
    t0 = Clock::now();
    std::vector<glm::vec4> region = composite(ranks, uint64_t(mine_pixels), received_counts, incoming);
    s.composite_ms = ms_since(t0);

    // Step 5: rank 0 collects the regions.
    t0 = Clock::now();
    std::vector<glm::vec4> image;
    if (me == 0) {
        image.assign(size_t(regions.width) * regions.height, glm::vec4(0.0f));
        std::copy(region.begin(), region.end(), image.begin());  // rank 0's region starts at pixel 0
        std::vector<MPI_Request> requests;
        for (uint r = 1; r < ranks; ++r) {
            if (regions.pixel_count(r) == 0) continue;
            requests.emplace_back();
            MPI_Irecv(image.data() + regions.first_pixel(r), int(regions.pixel_count(r)), rgba_type, int(r), 0, MPI_COMM_WORLD,
                      &requests.back());
        }
        MPI_Waitall(int(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
    } else if (!region.empty()) {
        MPI_Send(region.data(), int(region.size()), rgba_type, 0, 0, MPI_COMM_WORLD);
        s.bytes_sent += region.size() * sizeof(glm::vec4);
    }
    s.gather_ms = ms_since(t0);
    MPI_Type_free(&fragment_type);
    MPI_Type_free(&rgba_type);
    if (stats) *stats = s;
    return image;
}

}  // namespace sm
