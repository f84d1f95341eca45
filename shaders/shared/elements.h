// Element types, their VTK vertex and face order, encoded element ids, the XOR-compacted element
// records of thesis 3.1.3, and their reconstruction. Shared by the GLSL marcher and the C++
// preprocessor: this is the one place these orders are written down.
//
// Vertex order is VTK's:
//   tet      v0 v1 v2 a triangle, v3 the apex
//   pyramid  v0..v3 the base quad, v4 the apex
//   wedge    v0 v1 v2 one triangle, v3 v4 v5 the other; edges v0-v3, v1-v4, v2-v5
//   hex      v0..v3 the bottom quad, v4..v7 above them in the same order
// Faces are VTK's (vtkTetra::GetFaceArray and siblings), in VTK's face and vertex order; a test
// checks them against VTK. For a well-formed cell every face's right-hand normal points out of
// the cell. Cells are re-wound from the face graph at load time (renderer/mesh/topology.cpp), so
// neighbours always list a shared face in opposite orders, which the reconstruction below relies on.
#ifndef SM_ELEMENTS_H
#define SM_ELEMENTS_H

#include "glsl_cpp.h"

SM_BEGIN

SM_CONST uint SM_TET = 0u;
SM_CONST uint SM_PYR = 1u;
SM_CONST uint SM_WED = 2u;
SM_CONST uint SM_HEX = 3u;
SM_CONST uint SM_ELEMENT_TYPES = 4u;
SM_CONST uint SM_MAX_VERTICES = 8u;
SM_CONST uint SM_MAX_FACES = 6u;

SM_CONST uint SM_VERTEX_COUNT[4] = SM_ARRAY(uint, 4) 4u, 5u, 6u, 8u SM_ARRAY_END;
SM_CONST uint SM_FACE_COUNT[4] = SM_ARRAY(uint, 4) 4u, 5u, 5u, 6u SM_ARRAY_END;

// SM_FACES[(type * SM_MAX_FACES + face) * 4 + k]: local vertex k of a face; triangles end in
// SM_FACE_PAD. Rows past a type's face count are padding.
SM_CONST uint SM_FACE_PAD = 255u;
SM_CONST uint SM_FACES[96] = SM_ARRAY(uint, 96)
    0u, 1u, 3u, 255u,   1u, 2u, 3u, 255u,   2u, 0u, 3u, 255u,   0u, 2u, 1u, 255u,
    255u, 255u, 255u, 255u,   255u, 255u, 255u, 255u,
    0u, 3u, 2u, 1u,   0u, 1u, 4u, 255u,   1u, 2u, 4u, 255u,   2u, 3u, 4u, 255u,   3u, 0u, 4u, 255u,
    255u, 255u, 255u, 255u,
    0u, 1u, 2u, 255u,   3u, 5u, 4u, 255u,   0u, 3u, 4u, 1u,   1u, 4u, 5u, 2u,   2u, 5u, 3u, 0u,
    255u, 255u, 255u, 255u,
    0u, 4u, 7u, 3u,   1u, 2u, 6u, 5u,   0u, 1u, 5u, 4u,   3u, 7u, 6u, 2u,   0u, 3u, 2u, 1u,
    4u, 5u, 6u, 7u
SM_ARRAY_END;

SM_INLINE uint sm_face_vertex(uint type, uint face, uint k) {
    return SM_FACES[(type * SM_MAX_FACES + face) * 4u + k];
}

SM_INLINE uint sm_face_size(uint type, uint face) {
    return sm_face_vertex(type, face, 3u) == SM_FACE_PAD ? 3u : 4u;
}

// Encoded element id (thesis 3.1.2, pbrt style): type in the low 2 bits, index into that type's
// array in the upper 30. All ones means "no element" (a shell face has no neighbour), so the
// largest index is 2^30 - 2.
SM_CONST uint SM_NO_ELEMENT = 0xFFFFFFFFu;
SM_CONST uint SM_MAX_ELEMENT_INDEX = 0x3FFFFFFEu;

SM_INLINE uint sm_encode_element(uint type, uint index) { return (index << 2u) | type; }
SM_INLINE uint sm_element_type(uint code) { return code & 3u; }
SM_INLINE uint sm_element_index(uint code) { return code >> 2u; }

// XOR-compacted records (thesis figure 3.2): 4, 16, 16 and 32 bytes.
//   tet  vx = v0 ^ v1 ^ v2 ^ v3; the ids are stored in the order sm_tet_canonical gives them, so
//        that a tet rebuilt from any face has the same vertex (and so face) order as stored
//   pyr  dx = v0 ^ v2, diag = {v1, v3}, top = v4; the base is rotated so that v0 < v2, which
//        lets a pyramid be rebuilt from ids alone (a half turn of the base is a symmetry)
//   wed  dx = {v2 ^ v3, v1 ^ v5}, diag = {v0, v4}
//   hex  all eight ids
struct TetRecord {
    uint vx;
};
struct PyrRecord {
    uint dx;
    uint diag[2];
    uint top;
};
struct WedRecord {
    uint dx[2];
    uint diag[2];
};
struct HexRecord {
    uint v[8];
};

// A point on the device takes 16 bytes: x, y, z in world units and in w the field's value there,
// so that the point and its value load together as two 64-bit words (shaders/march_device.h).
// The CPU reference reads the mesh's own 12-byte points and its values.
SM_CONST uint SM_DEVICE_POINT_BYTES = 16u;

// Quads are split into two triangles along the diagonal through their smallest vertex id, so
// both elements that share a face, and the shell, see the same two triangles. Cluster point ids
// follow position (renderer/mesh/partition.h), so clusters that share a quad split it alike too. Returns r: the
// triangles are (q[r], q[r+1], q[r+2]) and (q[r], q[r+2], q[r+3]), indices mod 4.
SM_INLINE uint sm_quad_split(SM_IN_ARRAY(uint, q, 4)) {
    uint r = 0u, smallest = q[0];
    for (uint k = 1u; k < 4u; ++k) {
        if (q[k] < smallest) {
            r = k;
            smallest = q[k];
        }
    }
    return r;
}

// Shell triangles: three vertex ids in outward order plus the encoded element behind them. A
// cluster's shell buffer holds its quad faces first, as consecutive pairs (2i, 2i+1) made by
// sm_quad_split, then its triangle faces; the cluster records how many triangles are quad halves.
struct ShellTriangle {
    uint v[3];
    uint element;
};

// The quad a pair of shell triangles came from, in outward order.
SM_INLINE void sm_shell_quad(ShellTriangle first, ShellTriangle second, SM_OUT_ARRAY(uint, K, 4)) {
    K[0] = first.v[0];
    K[1] = first.v[1];
    K[2] = first.v[2];
    K[3] = second.v[2];
}

// The face an element shares with its neighbour, as the neighbour sees it: the same vertex ids
// in reversed (so again outward) order. v holds the element's ids in VTK order.
SM_INLINE uint sm_entry_face(uint type, uint face, SM_IN_ARRAY(uint, v, 8), SM_OUT_ARRAY(uint, K, 4)) {
    uint n = sm_face_size(type, face);
    K[3] = SM_NO_ELEMENT;
    for (uint k = 0u; k < n; ++k) {
        K[k] = v[sm_face_vertex(type, face, (n - k) % n)];
    }
    return n;
}

// A tet's ids sorted, then the last two swapped if sorting was an odd permutation: the same
// order for every even permutation of the same tet, and the orientation kept.
SM_INLINE void sm_tet_canonical(SM_INOUT_ARRAY(uint, v, 8)) {
    bool odd = false;
    for (uint i = 0u; i < 3u; ++i) {
        for (uint j = 0u; j < 3u - i; ++j) {
            if (v[j] > v[j + 1u]) {
                uint x = v[j];
                v[j] = v[j + 1u];
                v[j + 1u] = x;
                odd = !odd;
            }
        }
    }
    if (odd) {
        uint x = v[2];
        v[2] = v[3];
        v[3] = x;
    }
}

// Position of id among the first n entries of K, or 4 when it is not there.
SM_INLINE uint sm_find(SM_IN_ARRAY(uint, K, 4), uint n, uint id) {
    for (uint k = 0u; k < n; ++k) {
        if (K[k] == id) return k;
    }
    return 4u;
}

// Reconstruction (thesis 3.1.3): from the entry face K (n ids in the element's outward order) and
// the element's record, its vertex ids exactly as stored, in VTK order, so that its faces index
// the neighbour table. Returns false when K does not fit the record, which only a broken mesh
// produces.
SM_INLINE bool sm_tet_vertices(TetRecord r, SM_IN_ARRAY(uint, K, 4), uint n, SM_OUT_ARRAY(uint, v, 8)) {
    // K is then the face (v0, v2, v1), VTK's face 3.
    v[0] = K[0];
    v[2] = K[1];
    v[1] = K[2];
    v[3] = r.vx ^ K[0] ^ K[1] ^ K[2];
    sm_tet_canonical(v);
    return n == 3u;
}

SM_INLINE bool sm_pyr_vertices(PyrRecord r, SM_IN_ARRAY(uint, K, 4), uint n, SM_OUT_ARRAY(uint, v, 8)) {
    uint a = SM_NO_ELEMENT;
    if (n == 4u) {
        // The base: the two ids that are not diagonal ids are v0 and v2.
        uint b = SM_NO_ELEMENT;
        for (uint k = 0u; k < 4u; ++k) {
            if (K[k] != r.diag[0] && K[k] != r.diag[1]) {
                if (a == SM_NO_ELEMENT) a = K[k];
                else b = K[k];
            }
        }
        if (b == SM_NO_ELEMENT || (a ^ b) != r.dx) return false;
    } else {
        // A side: the apex, one diagonal id, and one of v0, v2.
        if (sm_find(K, 3u, r.top) == 4u) return false;
        for (uint k = 0u; k < 3u; ++k) {
            if (K[k] != r.top && K[k] != r.diag[0] && K[k] != r.diag[1]) a = K[k];
        }
        if (a == SM_NO_ELEMENT) return false;
    }
    uint c = r.dx ^ a;
    v[0] = min(a, c);
    v[1] = r.diag[0];
    v[2] = max(a, c);
    v[3] = r.diag[1];
    v[4] = r.top;
    return true;
}

SM_INLINE bool sm_wed_vertices(WedRecord r, SM_IN_ARRAY(uint, K, 4), uint n, SM_OUT_ARRAY(uint, v, 8)) {
    uint i0 = sm_find(K, n, r.diag[0]);
    uint i4 = sm_find(K, n, r.diag[1]);
    v[0] = r.diag[0];
    v[4] = r.diag[1];
    if (n == 3u) {
        if (i0 < 3u && i4 == 4u) {  // face 0: (v0, v1, v2)
            v[1] = K[(i0 + 1u) % 3u];
            v[2] = K[(i0 + 2u) % 3u];
            v[3] = r.dx[0] ^ v[2];
            v[5] = r.dx[1] ^ v[1];
        } else if (i4 < 3u && i0 == 4u) {  // face 1: (v3, v5, v4)
            v[3] = K[(i4 + 1u) % 3u];
            v[5] = K[(i4 + 2u) % 3u];
            v[2] = r.dx[0] ^ v[3];
            v[1] = r.dx[1] ^ v[5];
        } else {
            return false;
        }
    } else if (i0 < 4u && i4 < 4u) {  // face 2: (v0, v3, v4, v1)
        if (K[(i0 + 2u) % 4u] != r.diag[1]) return false;
        v[3] = K[(i0 + 1u) % 4u];
        v[1] = K[(i0 + 3u) % 4u];
        v[2] = r.dx[0] ^ v[3];
        v[5] = r.dx[1] ^ v[1];
    } else if (i4 < 4u) {  // face 3: (v1, v4, v5, v2)
        v[5] = K[(i4 + 1u) % 4u];
        v[2] = K[(i4 + 2u) % 4u];
        v[1] = K[(i4 + 3u) % 4u];
        v[3] = r.dx[0] ^ v[2];
    } else if (i0 < 4u) {  // face 4: (v2, v5, v3, v0)
        v[2] = K[(i0 + 1u) % 4u];
        v[5] = K[(i0 + 2u) % 4u];
        v[3] = K[(i0 + 3u) % 4u];
        v[1] = r.dx[1] ^ v[5];
    } else {
        return false;
    }
    return true;
}

SM_INLINE void sm_hex_vertices(HexRecord r, SM_OUT_ARRAY(uint, v, 8)) {
    for (uint k = 0u; k < 8u; ++k) v[k] = r.v[k];
}

SM_END

#endif
