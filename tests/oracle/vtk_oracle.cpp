// The VTK image oracle: see vtk_oracle.h for the contract. VTK and the standard library only.
#include "tests/oracle/vtk_oracle.h"

#include <vtkCallbackCommand.h>
#include <vtkCellArray.h>
#include <vtkCellType.h>
#include <vtkCommand.h>
#include <vtkDataArray.h>
#include <vtkGenericCell.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkSmartPointer.h>
#include <vtkStaticCellLocator.h>
#include <vtkUnstructuredGrid.h>
#include <vtkUnstructuredGridReader.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>
#include <vtkXMLPUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <thread>

namespace oracle {
namespace {

using Vec3 = std::array<double, 3>;

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 cross(const Vec3& a, const Vec3& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
Vec3 normalize(const Vec3& a, const char* what) {
    const double n = std::sqrt(dot(a, a));
    if (!(n > 0.0) || !std::isfinite(n)) throw std::runtime_error(std::string("oracle: degenerate camera: ") + what);
    return {a[0] / n, a[1] / n, a[2] / n};
}

// ---------------------------------------------------------------------------------------------
// Reading

std::string lower_extension(const std::string& file) {
    const auto slash = file.find_last_of("/\\");
    const auto dot_pos = file.find_last_of('.');
    if (dot_pos == std::string::npos || (slash != std::string::npos && dot_pos < slash)) return "";
    std::string ext = file.substr(dot_pos + 1);
    for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    return ext;
}

std::string directory_of(const std::string& file) {
    const auto slash = file.find_last_of("/\\");
    return slash == std::string::npos ? std::string() : file.substr(0, slash + 1);
}

void require_readable(const std::string& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw std::runtime_error("oracle: cannot open " + file);
}

// Collects VTK error (and warning) events of one algorithm so they become exceptions, not stderr.
struct ErrorCatcher {
    std::string errors;
    vtkNew<vtkCallbackCommand> command;
    ErrorCatcher() {
        command->SetClientData(this);
        command->SetCallback([](vtkObject*, unsigned long, void* client, void* call) {
            auto* self = static_cast<ErrorCatcher*>(client);
            const char* msg = static_cast<const char*>(call);
            self->errors += msg ? msg : "(unknown VTK error)";
            self->errors += '\n';
        });
    }
    void watch(vtkObject* o) { o->AddObserver(vtkCommand::ErrorEvent, command); }
};

template <class Reader>
vtkSmartPointer<vtkUnstructuredGrid> read_with(const std::string& file) {
    vtkNew<Reader> reader;
    ErrorCatcher catcher;
    catcher.watch(reader);
    reader->SetFileName(file.c_str());
    reader->Update();
    vtkSmartPointer<vtkUnstructuredGrid> out = reader->GetOutput();
    if (!catcher.errors.empty()) throw std::runtime_error("oracle: reading " + file + " failed: " + catcher.errors);
    if (!out) throw std::runtime_error("oracle: reading " + file + " gave no unstructured grid");
    return out;
}

vtkSmartPointer<vtkUnstructuredGrid> load(const std::string& file, int depth) {
    if (depth > 4) throw std::runtime_error("oracle: .pvd files nest too deep at " + file);
    require_readable(file);
    const std::string ext = lower_extension(file);
    if (ext == "vtu") return read_with<vtkXMLUnstructuredGridReader>(file);
    if (ext == "pvtu") return read_with<vtkXMLPUnstructuredGridReader>(file);  // all pieces appended
    if (ext == "vtk") {
        vtkNew<vtkUnstructuredGridReader> probe;
        probe->SetFileName(file.c_str());
        if (!probe->IsFileUnstructuredGrid())
            throw std::runtime_error("oracle: " + file + " is not a legacy VTK unstructured grid");
        return read_with<vtkUnstructuredGridReader>(file);
    }
    if (ext == "pvd") {
        vtkNew<vtkXMLDataParser> parser;
        ErrorCatcher catcher;
        catcher.watch(parser);
        parser->SetFileName(file.c_str());
        if (!parser->Parse() || !catcher.errors.empty())
            throw std::runtime_error("oracle: cannot parse " + file + ": " + catcher.errors);
        vtkXMLDataElement* root = parser->GetRootElement();
        vtkXMLDataElement* collection = root ? root->FindNestedElementWithName("Collection") : nullptr;
        if (!collection) throw std::runtime_error("oracle: " + file + " has no <Collection>");
        for (int e = 0; e < collection->GetNumberOfNestedElements(); ++e) {
            vtkXMLDataElement* ds = collection->GetNestedElement(e);
            if (!ds->GetName() || std::string(ds->GetName()) != "DataSet") continue;
            const char* name = ds->GetAttribute("file");
            if (!name || !*name) throw std::runtime_error("oracle: " + file + ": <DataSet> without file=");
            std::string path = name;
            if (path[0] != '/') path = directory_of(file) + path;
            return load(path, depth + 1);
        }
        throw std::runtime_error("oracle: " + file + " lists no <DataSet>");
    }
    throw std::runtime_error("oracle: unsupported file type '" + ext + "' of " + file);
}

// ---------------------------------------------------------------------------------------------
// Transfer function

struct Lookup {
    std::vector<std::array<double, 4>> rgb;
    std::vector<std::array<double, 2>> opacity;

    explicit Lookup(const TransferFunction& tf) : rgb(tf.rgb), opacity(tf.opacity) {
        std::stable_sort(rgb.begin(), rgb.end(), [](const auto& a, const auto& b) { return a[0] < b[0]; });
        std::stable_sort(opacity.begin(), opacity.end(), [](const auto& a, const auto& b) { return a[0] < b[0]; });
    }

    // Piecewise-linear interpolation of the columns 1..N-1 of sorted points; clamped outside.
    template <std::size_t N>
    static void eval(const std::vector<std::array<double, N>>& pts, double x, double* out) {
        if (pts.empty()) {
            for (std::size_t c = 1; c < N; ++c) out[c - 1] = 0.0;
            return;
        }
        if (!(x > pts.front()[0])) {  // also NaN -> first value
            for (std::size_t c = 1; c < N; ++c) out[c - 1] = pts.front()[c];
            return;
        }
        if (x >= pts.back()[0]) {
            for (std::size_t c = 1; c < N; ++c) out[c - 1] = pts.back()[c];
            return;
        }
        // first point with x_p > x; its predecessor has x_p <= x
        const auto hi = std::upper_bound(pts.begin(), pts.end(), x,
                                         [](double v, const std::array<double, N>& p) { return v < p[0]; });
        const auto lo = hi - 1;
        const double span = (*hi)[0] - (*lo)[0];
        const double w = span > 0.0 ? (x - (*lo)[0]) / span : 1.0;
        for (std::size_t c = 1; c < N; ++c) out[c - 1] = (*lo)[c] + w * ((*hi)[c] - (*lo)[c]);
    }

    void colour(double x, double c[3]) const { eval<4>(rgb, x, c); }
    double alpha(double x) const {
        double a = 0.0;
        eval<2>(opacity, x, &a);
        return std::min(1.0, std::max(0.0, a));
    }
};

// ---------------------------------------------------------------------------------------------
// The mesh prepared for sampling: only its 3-D cells, with one scalar per point.

bool counts(int type) {
    return type == VTK_TETRA || type == VTK_VOXEL || type == VTK_HEXAHEDRON || type == VTK_WEDGE ||
           type == VTK_PYRAMID;
}

struct Volume {
    vtkSmartPointer<vtkUnstructuredGrid> cells;  // shares the input's points
    vtkSmartPointer<vtkStaticCellLocator> locator;
    std::vector<double> value;  // per point
    double bounds[6];
    bool empty = true;
};

Volume prepare(vtkUnstructuredGrid* grid, const std::string& field) {
    if (!grid) throw std::runtime_error("oracle: null grid");
    Volume v;
    grid->GetBounds(v.bounds);

    vtkDataArray* array = field.empty() ? grid->GetPointData()->GetScalars()
                                        : grid->GetPointData()->GetArray(field.c_str());
    if (!array) {
        std::string names;
        for (int a = 0; a < grid->GetPointData()->GetNumberOfArrays(); ++a) {
            const char* n = grid->GetPointData()->GetArrayName(a);
            names += std::string(" ") + (n ? n : "(unnamed)");
        }
        throw std::runtime_error("oracle: no point array '" + field + "'; point arrays:" + names);
    }
    const vtkIdType np = grid->GetNumberOfPoints();
    if (array->GetNumberOfTuples() < np) throw std::runtime_error("oracle: point array '" + field + "' is too short");
    const int nc = array->GetNumberOfComponents();
    v.value.resize(static_cast<std::size_t>(np));
    for (vtkIdType p = 0; p < np; ++p) {
        if (nc == 1) {
            v.value[p] = array->GetComponent(p, 0);
        } else {
            double s = 0.0;
            for (int c = 0; c < nc; ++c) {
                const double q = array->GetComponent(p, c);
                s += q * q;
            }
            v.value[p] = std::sqrt(s);
        }
    }

    v.cells = vtkSmartPointer<vtkUnstructuredGrid>::New();
    v.cells->SetPoints(grid->GetPoints());
    const vtkIdType n = grid->GetNumberOfCells();
    v.cells->Allocate(n);
    vtkNew<vtkIdList> ids;
    for (vtkIdType c = 0; c < n; ++c) {
        const int type = grid->GetCellType(c);
        if (!counts(type)) continue;
        grid->GetCellPoints(c, ids);
        v.cells->InsertNextCell(type, ids);
    }
    v.empty = v.cells->GetNumberOfCells() == 0 || !grid->GetPoints();
    if (!v.empty) {
        v.locator = vtkSmartPointer<vtkStaticCellLocator>::New();
        v.locator->SetDataSet(v.cells);
        v.locator->BuildLocator();
    }
    return v;
}

// Ray / axis-aligned box: the parameter interval [t0, t1] inside the box; false on a miss.
bool ray_box(const Vec3& o, const Vec3& d, const double b[6], double& t0, double& t1) {
    t0 = -std::numeric_limits<double>::infinity();
    t1 = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        const double lo = b[2 * a], hi = b[2 * a + 1];
        if (d[a] == 0.0) {
            if (o[a] < lo || o[a] > hi) return false;
            continue;
        }
        double ta = (lo - o[a]) / d[a], tb = (hi - o[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    return t0 <= t1;
}

// A sample is inside a cell when none of the cell's interpolation weights (barycentric for the
// tetrahedron, the iso-parametric shape functions for the others: all are >= 0 exactly inside the
// cell) is below -kInside. VTK's own FindCell is looser (it takes points up to about 1e-3 of a cell
// outside it, extrapolating), so its answer is checked and, when it is only that loosely inside,
// every cell of the locator's bin is tried and the one holding the point best is taken.
constexpr double kInside = 1e-6;

double min_weight(const std::vector<double>& w, vtkIdType n) {
    double m = std::numeric_limits<double>::infinity();
    for (vtkIdType p = 0; p < n; ++p) m = std::min(m, w[p]);
    return m;
}

bool locate(const Volume& vol, double x[3], vtkGenericCell* cell, double pcoords[3], std::vector<double>& weights,
            std::vector<double>& scratch, vtkIdList* candidates) {
    const vtkIdType id = vol.locator->FindCell(x, 0.0, cell, pcoords, weights.data());
    if (id < 0) return false;
    if (min_weight(weights, cell->GetNumberOfPoints()) >= -kInside) return true;

    const double box[6] = {x[0], x[0], x[1], x[1], x[2], x[2]};
    vol.locator->FindCellsWithinBounds(const_cast<double*>(box), candidates);
    vtkIdType best = -1;
    double best_min = -std::numeric_limits<double>::infinity();
    double pc[3], dist2;
    int sub_id;
    for (vtkIdType c = 0; c < candidates->GetNumberOfIds(); ++c) {
        const vtkIdType cid = candidates->GetId(c);
        vol.cells->GetCell(cid, cell);
        if (cell->EvaluatePosition(x, nullptr, sub_id, pc, dist2, scratch.data()) < 0) continue;
        const double m = min_weight(scratch, cell->GetNumberOfPoints());
        if (m > best_min) {
            best_min = m;
            best = cid;
            std::copy(scratch.begin(), scratch.end(), weights.begin());
            std::copy(pc, pc + 3, pcoords);
        }
    }
    if (best < 0 || best_min < -kInside) return false;
    vol.cells->GetCell(best, cell);
    return true;
}

}  // namespace

std::vector<float> render(vtkUnstructuredGrid* grid, const Params& params, const Camera& camera,
                          const TransferFunction& tf) {
    const int W = params.width, H = params.height;
    if (W <= 0 || H <= 0) throw std::runtime_error("oracle: image size must be positive");
    if (!(params.dt > 0.0) || !std::isfinite(params.dt)) throw std::runtime_error("oracle: dt must be positive");
    if (!(params.unit_distance > 0.0)) throw std::runtime_error("oracle: unit_distance must be positive");
    if (!(camera.fovy_deg > 0.0 && camera.fovy_deg < 180.0)) throw std::runtime_error("oracle: fovy out of (0, 180)");

    std::vector<float> image(static_cast<std::size_t>(W) * H * 4, 0.0f);
    const Volume vol = prepare(grid, params.field);
    if (vol.empty) return image;
    const Lookup lut(tf);

    const Vec3 eye = camera.eye;
    const Vec3 f = normalize(sub(camera.look, camera.eye), "eye == look");
    const Vec3 r = normalize(cross(f, camera.up), "up parallel to the view direction");
    const Vec3 u = cross(r, f);
    const double pi = 3.14159265358979323846;
    const double h = std::tan(camera.fovy_deg * pi / 360.0);
    const double aspect = static_cast<double>(W) / H;
    const double dt = params.dt;
    const double exponent = dt / params.unit_distance;
    const double termination = params.termination;
    const int max_cell = std::max(8, vol.cells->GetMaxCellSize());

    unsigned nthreads = std::max(1u, std::thread::hardware_concurrency());
    nthreads = std::min<unsigned>(nthreads, static_cast<unsigned>(H));
    // per-thread VTK scratch objects, made here rather than in the threads
    std::vector<vtkSmartPointer<vtkGenericCell>> gcells(nthreads);
    std::vector<vtkSmartPointer<vtkIdList>> id_lists(nthreads);
    for (unsigned t = 0; t < nthreads; ++t) {
        gcells[t] = vtkSmartPointer<vtkGenericCell>::New();
        id_lists[t] = vtkSmartPointer<vtkIdList>::New();
    }

    auto work = [&](unsigned thread) {
        vtkGenericCell* cell = gcells[thread];
        std::vector<double> weights(static_cast<std::size_t>(max_cell));
        std::vector<double> scratch(static_cast<std::size_t>(max_cell));
        vtkIdList* candidates = id_lists[thread];
        double pcoords[3], x[3], rgb[3];
        for (int j = static_cast<int>(thread); j < H; j += static_cast<int>(nthreads)) {
            for (int i = 0; i < W; ++i) {
                const double sx = (2.0 * (i + 0.5) / W - 1.0) * h * aspect;
                const double sy = (1.0 - 2.0 * (j + 0.5) / H) * h;
                Vec3 dir = {f[0] + sx * r[0] + sy * u[0], f[1] + sx * r[1] + sy * u[1], f[2] + sx * r[2] + sy * u[2]};
                const double len = std::sqrt(dot(dir, dir));  // >= 1: f is a unit vector orthogonal to r, u
                for (double& d : dir) d /= len;
                double t0, t1;
                if (!ray_box(eye, dir, vol.bounds, t0, t1) || t1 < 0.0) continue;
                // Samples before the box entry lie in no cell; start one step early to be safe.
                long long k = std::max<long long>(0, static_cast<long long>(std::floor(std::max(0.0, t0) / dt)) - 1);
                double C[3] = {0.0, 0.0, 0.0}, A = 0.0;
                for (;; ++k) {
                    const double t = static_cast<double>(k) * dt;
                    if (t > t1) break;
                    for (int a = 0; a < 3; ++a) x[a] = eye[a] + t * dir[a];
                    if (!locate(vol, x, cell, pcoords, weights, scratch, candidates)) continue;
                    const vtkIdType npts = cell->GetNumberOfPoints();
                    double s = 0.0;
                    for (vtkIdType p = 0; p < npts; ++p) s += weights[p] * vol.value[cell->GetPointId(p)];
                    const double a = lut.alpha(s);
                    const double alpha = 1.0 - std::pow(1.0 - a, exponent);
                    if (alpha <= 0.0) continue;
                    lut.colour(s, rgb);
                    const double w = (1.0 - A) * alpha;
                    for (int c = 0; c < 3; ++c) C[c] += w * rgb[c];
                    A += w;
                    if (A >= termination) break;
                }
                float* px = &image[(static_cast<std::size_t>(j) * W + i) * 4];
                px[0] = static_cast<float>(C[0]);
                px[1] = static_cast<float>(C[1]);
                px[2] = static_cast<float>(C[2]);
                px[3] = static_cast<float>(A);
            }
        }
    };

    if (nthreads == 1) {
        work(0);
    } else {
        std::vector<std::thread> pool;
        for (unsigned t = 0; t < nthreads; ++t) pool.emplace_back(work, t);
        for (auto& th : pool) th.join();
    }
    return image;
}

std::vector<float> render(const std::string& file, const Params& params, const Camera& camera,
                          const TransferFunction& tf) {
    vtkSmartPointer<vtkUnstructuredGrid> grid = load(file, 0);
    return render(grid.Get(), params, camera, tf);
}

}  // namespace oracle
