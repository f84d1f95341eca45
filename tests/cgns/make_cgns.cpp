// Writes the CGNS test files with the CGNS library's own mid-level writer (Debian's libcgns), not
// VTK, which reads them:
//   make_cgns DIR
// DIR/bent.cgns       a channel bent along y = 0.35 sin(pi x) and tapered in z, cut across x into
//                     three unstructured zones: 288 hexahedra, 576 prisms, 1,728 tetrahedra; two
//                     vertex solutions (T and Velocity) at the times 0.5 and 1, listed by
//                     BaseIterativeData and ZoneIterativeData's FlowSolutionPointers
// DIR/steady.cgns     one zone, one MIXED section of hexahedra and prisms and a boundary section of
//                     quadrilaterals; a vertex solution (T) and a cell-centred one (P); no times
// DIR/structured.cgns an unstructured zone and a structured one ('Block')
// DIR/tiny.cgns       bent.cgns's layout at 12 tetrahedra: the fuzzer's seed
// DIR/broken/*.cgns   small files, each with one claim that its nodes cannot hold (see write_broken)
// Every face of the bent channel is planar (x = u; y and z move along straight lines in v and w),
// so the zones' shared faces match whatever their cells.
#include <cgnslib.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include <sys/stat.h>

namespace {

void check(int status, const char* what) {
    if (status == CG_OK) return;
    std::fprintf(stderr, "make_cgns: %s: %s\n", what, cg_get_error());
    std::exit(1);
}

struct Lattice {
    int nu, nv, nw;  // cells along each axis of the whole channel
    int u0, u1;      // this zone's cells along u
    int points_u() const { return u1 - u0 + 1; }
    int points() const { return points_u() * (nv + 1) * (nw + 1); }
    // 1-based CGNS node number of lattice point (i, j, k), i counted from u0.
    cgsize_t node(int i, int j, int k) const { return cgsize_t(1 + i + points_u() * (j + (nv + 1) * k)); }
};

struct Point {
    double x, y, z;
};

Point place(const Lattice& l, int i, int j, int k) {
    const double s = double(l.u0 + i) / l.nu, t = double(j) / l.nv, w = double(k) / l.nw;
    return {1.6 * s, 0.5 * t + 0.35 * std::sin(M_PI * s), w * (0.4 + 0.3 * s)};
}

double temperature(const Point& p, int step) {
    return 300.0 + 40.0 * std::sin(2.2 * p.x + 0.9 * step) * std::cos(3.0 * p.y) + 25.0 * p.z;
}

enum class Cells { Hexa, Penta, Tetra, Mixed };

// The cells of one hexahedron of the lattice as CGNS numbers them.
void cells_of(const Lattice& l, int i, int j, int k, Cells kind, std::vector<cgsize_t>& conn) {
    const cgsize_t n[8] = {l.node(i, j, k),         l.node(i + 1, j, k),     l.node(i + 1, j + 1, k),     l.node(i, j + 1, k),
                           l.node(i, j, k + 1),     l.node(i + 1, j, k + 1), l.node(i + 1, j + 1, k + 1), l.node(i, j + 1, k + 1)};
    auto add = [&](std::initializer_list<int> corners) {
        for (int c : corners) conn.push_back(n[c]);
    };
    switch (kind) {
        case Cells::Hexa: add({0, 1, 2, 3, 4, 5, 6, 7}); break;
        case Cells::Penta:
            add({0, 1, 2, 4, 5, 6});
            add({0, 2, 3, 4, 6, 7});
            break;
        case Cells::Tetra:  // Kuhn's six around the diagonal 0-6: conforming across the lattice
            add({0, 1, 2, 6});
            add({0, 2, 3, 6});
            add({0, 3, 7, 6});
            add({0, 7, 4, 6});
            add({0, 4, 5, 6});
            add({0, 5, 1, 6});
            break;
        case Cells::Mixed: break;
    }
}

struct Zone {
    int id;
    cgsize_t cells;
    std::vector<Point> points;
};

// A zone of the lattice's cells u0..u1 of one kind. Mixed: hexahedra in the first half along u,
// prisms after (their quadrilateral faces meet the hexahedra's), each cell led by its type.
Zone write_zone(int fn, int base, const char* name, const Lattice& l, Cells kind) {
    std::vector<Point> points;
    std::vector<double> x, y, z;
    for (int k = 0; k <= l.nw; ++k)
        for (int j = 0; j <= l.nv; ++j)
            for (int i = 0; i < l.points_u(); ++i) {
                Point p = place(l, i, j, k);
                points.push_back(p);
                x.push_back(p.x);
                y.push_back(p.y);
                z.push_back(p.z);
            }
    std::vector<cgsize_t> conn, mixed, offsets{0};
    cgsize_t cells = 0;
    for (int k = 0; k < l.nw; ++k)
        for (int j = 0; j < l.nv; ++j)
            for (int i = 0; i < l.u1 - l.u0; ++i) {
                if (kind != Cells::Mixed) {
                    cells_of(l, i, j, k, kind, conn);
                    continue;
                }
                const bool hexa = i < (l.u1 - l.u0) / 2;
                std::vector<cgsize_t> one;
                cells_of(l, i, j, k, hexa ? Cells::Hexa : Cells::Penta, one);
                const int npe = hexa ? 8 : 6;
                for (size_t c = 0; c < one.size(); c += size_t(npe)) {
                    mixed.push_back(hexa ? CGNS_ENUMV(HEXA_8) : CGNS_ENUMV(PENTA_6));
                    mixed.insert(mixed.end(), one.begin() + long(c), one.begin() + long(c) + npe);
                    offsets.push_back(cgsize_t(mixed.size()));
                    ++cells;
                }
            }
    const int npe = kind == Cells::Hexa ? 8 : kind == Cells::Penta ? 6 : 4;
    if (kind != Cells::Mixed) cells = cgsize_t(conn.size()) / npe;
    cgsize_t size[3] = {cgsize_t(points.size()), cells, 0};
    int zone = 0, c = 0, s = 0;
    check(cg_zone_write(fn, base, name, size, CGNS_ENUMV(Unstructured), &zone), "cg_zone_write");
    check(cg_coord_write(fn, base, zone, CGNS_ENUMV(RealDouble), "CoordinateX", x.data(), &c), "cg_coord_write");
    check(cg_coord_write(fn, base, zone, CGNS_ENUMV(RealDouble), "CoordinateY", y.data(), &c), "cg_coord_write");
    check(cg_coord_write(fn, base, zone, CGNS_ENUMV(RealDouble), "CoordinateZ", z.data(), &c), "cg_coord_write");
    const CGNS_ENUMT(ElementType_t) type = kind == Cells::Hexa    ? CGNS_ENUMV(HEXA_8)
                                           : kind == Cells::Penta ? CGNS_ENUMV(PENTA_6)
                                           : kind == Cells::Tetra ? CGNS_ENUMV(TETRA_4)
                                                                  : CGNS_ENUMV(MIXED);
    // CGNS 3.4 writes a MIXED section with its ElementStartOffset; VTK 9.1 reads the types inline.
    if (kind == Cells::Mixed)
        check(cg_poly_section_write(fn, base, zone, "Cells", type, 1, cells, 0, mixed.data(), offsets.data(), &s), "cg_poly_section_write");
    else
        check(cg_section_write(fn, base, zone, "Cells", type, 1, cells, 0, conn.data(), &s), "cg_section_write");
    return {zone, cells, points};
}

// A vertex solution: T and the components of Velocity, which VTK joins into one vector.
void write_vertex_solution(int fn, int base, const Zone& zone, const char* name, int step) {
    int sol = 0, f = 0;
    check(cg_sol_write(fn, base, zone.id, name, CGNS_ENUMV(Vertex), &sol), "cg_sol_write");
    std::vector<double> t, vx, vy, vz;
    for (const Point& p : zone.points) {
        t.push_back(temperature(p, step));
        vx.push_back(1.0 + 0.5 * p.y);
        vy.push_back(-0.3 * p.x * (step + 1));
        vz.push_back(0.2 * std::sin(4.0 * p.z));
    }
    check(cg_field_write(fn, base, zone.id, sol, CGNS_ENUMV(RealDouble), "T", t.data(), &f), "cg_field_write");
    check(cg_field_write(fn, base, zone.id, sol, CGNS_ENUMV(RealDouble), "VelocityX", vx.data(), &f), "cg_field_write");
    check(cg_field_write(fn, base, zone.id, sol, CGNS_ENUMV(RealDouble), "VelocityY", vy.data(), &f), "cg_field_write");
    check(cg_field_write(fn, base, zone.id, sol, CGNS_ENUMV(RealDouble), "VelocityZ", vz.data(), &f), "cg_field_write");
}

int open_file(const std::string& path) {
    int fn = 0;
    check(cg_set_file_type(CG_FILE_HDF5), "cg_set_file_type");
    check(cg_open(path.c_str(), CG_MODE_WRITE, &fn), ("cg_open " + path).c_str());
    return fn;
}

// Zones of the lattice cut across u, each of its kind; two vertex solutions as two times.
void write_unsteady(const std::string& path, const Lattice& whole, const std::vector<std::pair<const char*, Cells>>& zones) {
    int fn = open_file(path), base = 0;
    check(cg_base_write(fn, "Base", 3, 3, &base), "cg_base_write");
    check(cg_simulation_type_write(fn, base, CGNS_ENUMV(TimeAccurate)), "cg_simulation_type_write");
    const int steps = 2;
    const double times[steps] = {0.5, 1.0};
    check(cg_biter_write(fn, base, "TimeIterValues", steps), "cg_biter_write");
    check(cg_goto(fn, base, "BaseIterativeData_t", 1, "end"), "cg_goto");
    cgsize_t n = steps;
    check(cg_array_write("TimeValues", CGNS_ENUMV(RealDouble), 1, &n, times), "cg_array_write TimeValues");
    for (size_t z = 0; z < zones.size(); ++z) {
        Lattice l = whole;
        l.u0 = int(z) * whole.nu / int(zones.size());
        l.u1 = int(z + 1) * whole.nu / int(zones.size());
        Zone zone = write_zone(fn, base, zones[z].first, l, zones[z].second);
        char pointers[steps * 32];
        std::memset(pointers, ' ', sizeof pointers);
        for (int s = 0; s < steps; ++s) {
            std::string name = "FlowSolution" + std::to_string(s + 1);
            write_vertex_solution(fn, base, zone, name.c_str(), s);
            std::memcpy(pointers + 32 * s, name.data(), name.size());
        }
        check(cg_ziter_write(fn, base, zone.id, "ZoneIterativeData"), "cg_ziter_write");
        check(cg_goto(fn, base, "Zone_t", zone.id, "ZoneIterativeData_t", 1, "end"), "cg_goto");
        cgsize_t dims[2] = {32, steps};
        check(cg_array_write("FlowSolutionPointers", CGNS_ENUMV(Character), 2, dims, pointers), "cg_array_write FlowSolutionPointers");
    }
    check(cg_close(fn), "cg_close");
}

void write_steady(const std::string& path) {
    int fn = open_file(path), base = 0;
    check(cg_base_write(fn, "Base", 3, 3, &base), "cg_base_write");
    Lattice l{8, 4, 4, 0, 8};
    Zone zone = write_zone(fn, base, "Mixed", l, Cells::Mixed);
    // The bottom's quadrilaterals, numbered after the cells: a boundary section.
    std::vector<cgsize_t> quads;
    for (int j = 0; j < l.nv; ++j)
        for (int i = 0; i < l.nu; ++i)
            for (cgsize_t q : {l.node(i, j, 0), l.node(i, j + 1, 0), l.node(i + 1, j + 1, 0), l.node(i + 1, j, 0)}) quads.push_back(q);
    int s = 0, sol = 0, f = 0;
    check(cg_section_write(fn, base, zone.id, "Bottom", CGNS_ENUMV(QUAD_4), zone.cells + 1, zone.cells + cgsize_t(quads.size() / 4), 0,
                           quads.data(), &s),
          "cg_section_write Bottom");
    check(cg_sol_write(fn, base, zone.id, "NodeSolution", CGNS_ENUMV(Vertex), &sol), "cg_sol_write");
    std::vector<double> t;
    for (const Point& p : zone.points) t.push_back(temperature(p, 0));
    check(cg_field_write(fn, base, zone.id, sol, CGNS_ENUMV(RealDouble), "T", t.data(), &f), "cg_field_write");
    // P at the cells: the mean of a function at each cell's nodes, in the section's order.
    check(cg_sol_write(fn, base, zone.id, "CellSolution", CGNS_ENUMV(CellCenter), &sol), "cg_sol_write");
    std::vector<double> p;
    for (int k = 0; k < l.nw; ++k)
        for (int j = 0; j < l.nv; ++j)
            for (int i = 0; i < l.nu; ++i) {
                std::vector<cgsize_t> one;
                const bool hexa = i < l.nu / 2;
                cells_of(l, i, j, k, hexa ? Cells::Hexa : Cells::Penta, one);
                const size_t npe = hexa ? 8 : 6;
                for (size_t c = 0; c < one.size(); c += npe) {
                    double sum = 0;
                    for (size_t v = 0; v < npe; ++v) {
                        const Point& q = zone.points[size_t(one[c + v] - 1)];
                        sum += 1.0e5 + 800.0 * q.x * q.x - 600.0 * q.y + 300.0 * q.z;
                    }
                    p.push_back(sum / double(npe));
                }
            }
    check(cg_field_write(fn, base, zone.id, sol, CGNS_ENUMV(RealDouble), "P", p.data(), &f), "cg_field_write");
    check(cg_close(fn), "cg_close");
}

void write_structured(const std::string& path) {
    int fn = open_file(path), base = 0, zone = 0, c = 0;
    check(cg_base_write(fn, "Base", 3, 3, &base), "cg_base_write");
    write_zone(fn, base, "Unstructured", Lattice{2, 2, 2, 0, 2}, Cells::Hexa);
    cgsize_t size[9] = {3, 3, 3, 2, 2, 2, 0, 0, 0};
    check(cg_zone_write(fn, base, "Block", size, CGNS_ENUMV(Structured), &zone), "cg_zone_write");
    std::vector<double> x, y, z;
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 3; ++i) {
                x.push_back(2.0 + 0.5 * i);
                y.push_back(0.5 * j);
                z.push_back(0.5 * k);
            }
    check(cg_coord_write(fn, base, zone, CGNS_ENUMV(RealDouble), "CoordinateX", x.data(), &c), "cg_coord_write");
    check(cg_coord_write(fn, base, zone, CGNS_ENUMV(RealDouble), "CoordinateY", y.data(), &c), "cg_coord_write");
    check(cg_coord_write(fn, base, zone, CGNS_ENUMV(RealDouble), "CoordinateZ", z.data(), &c), "cg_coord_write");
    check(cg_close(fn), "cg_close");
}

// One zone of 8 hexahedra with a vertex solution, broken as named:
//   node_number       a cell names point 28 of 27
//   section_gap       the section's cells start at 2 (VTK's reader writes past its cell types)
//   short_coordinates CoordinateZ holds 3 values fewer than the zone's points
//   short_solution    T holds one value fewer than the zone's points
//   times             BaseIterativeData gives 3 steps, TimeValues 2 times
//   no_base           an HDF5 file of the CGNS library's with no base
void write_broken(const std::string& dir, const std::string& defect) {
    int fn = open_file(dir + "/" + defect + ".cgns"), base = 0, zone = 0, c = 0, s = 0, sol = 0, f = 0;
    if (defect == "no_base") {
        check(cg_close(fn), "cg_close");
        return;
    }
    check(cg_base_write(fn, "Base", 3, 3, &base), "cg_base_write");
    const Lattice l{2, 2, 2, 0, 2};
    std::vector<double> x, y, z, t;
    for (int k = 0; k <= l.nw; ++k)
        for (int j = 0; j <= l.nv; ++j)
            for (int i = 0; i <= l.nu; ++i) {
                Point p = place(l, i, j, k);
                x.push_back(p.x);
                y.push_back(p.y);
                z.push_back(p.z);
                t.push_back(temperature(p, 0));
            }
    std::vector<cgsize_t> conn;
    for (int k = 0; k < l.nw; ++k)
        for (int j = 0; j < l.nv; ++j)
            for (int i = 0; i < l.nu; ++i) cells_of(l, i, j, k, Cells::Hexa, conn);
    if (defect == "node_number") conn[13] = cgsize_t(x.size()) + 1;
    const cgsize_t cells = cgsize_t(conn.size() / 8);
    cgsize_t size[3] = {cgsize_t(x.size()), cells, 0};
    check(cg_zone_write(fn, base, "Hexahedra", size, CGNS_ENUMV(Unstructured), &zone), "cg_zone_write");
    check(cg_coord_write(fn, base, zone, CGNS_ENUMV(RealDouble), "CoordinateX", x.data(), &c), "cg_coord_write");
    check(cg_coord_write(fn, base, zone, CGNS_ENUMV(RealDouble), "CoordinateY", y.data(), &c), "cg_coord_write");
    if (defect == "short_coordinates") {
        check(cg_goto(fn, base, "Zone_t", zone, "GridCoordinates_t", 1, "end"), "cg_goto");
        cgsize_t n = cgsize_t(z.size()) - 3;
        check(cg_array_write("CoordinateZ", CGNS_ENUMV(RealDouble), 1, &n, z.data()), "cg_array_write");
    } else {
        check(cg_coord_write(fn, base, zone, CGNS_ENUMV(RealDouble), "CoordinateZ", z.data(), &c), "cg_coord_write");
    }
    if (defect == "section_gap")
        check(cg_section_write(fn, base, zone, "Cells", CGNS_ENUMV(HEXA_8), 2, cells, 0, conn.data() + 8, &s), "cg_section_write");
    else
        check(cg_section_write(fn, base, zone, "Cells", CGNS_ENUMV(HEXA_8), 1, cells, 0, conn.data(), &s), "cg_section_write");
    check(cg_sol_write(fn, base, zone, "FlowSolution", CGNS_ENUMV(Vertex), &sol), "cg_sol_write");
    if (defect == "short_solution") {
        check(cg_goto(fn, base, "Zone_t", zone, "FlowSolution_t", sol, "end"), "cg_goto");
        cgsize_t n = cgsize_t(t.size()) - 1;
        check(cg_array_write("T", CGNS_ENUMV(RealDouble), 1, &n, t.data()), "cg_array_write");
    } else {
        check(cg_field_write(fn, base, zone, sol, CGNS_ENUMV(RealDouble), "T", t.data(), &f), "cg_field_write");
    }
    if (defect == "times") {
        check(cg_biter_write(fn, base, "TimeIterValues", 3), "cg_biter_write");
        check(cg_goto(fn, base, "BaseIterativeData_t", 1, "end"), "cg_goto");
        const double times[2] = {0.0, 1.0};
        cgsize_t n = 2;
        check(cg_array_write("TimeValues", CGNS_ENUMV(RealDouble), 1, &n, times), "cg_array_write");
    }
    check(cg_close(fn), "cg_close");
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: make_cgns DIR\n");
        return 2;
    }
    const std::string dir = argv[1];
    write_unsteady(dir + "/bent.cgns", Lattice{24, 6, 6, 0, 24},
                   {{"Hexahedra", Cells::Hexa}, {"Prisms", Cells::Penta}, {"Tetrahedra", Cells::Tetra}});
    write_unsteady(dir + "/tiny.cgns", Lattice{2, 1, 1, 0, 2}, {{"Tetrahedra", Cells::Tetra}});
    write_steady(dir + "/steady.cgns");
    write_structured(dir + "/structured.cgns");
    const std::string broken = dir + "/broken";
    if (mkdir(broken.c_str(), 0755) != 0 && errno != EEXIST) {
        std::fprintf(stderr, "make_cgns: cannot make %s\n", broken.c_str());
        return 1;
    }
    for (const char* defect : {"node_number", "section_gap", "short_coordinates", "short_solution", "times", "no_base"})
        write_broken(broken, defect);
    return 0;
}
