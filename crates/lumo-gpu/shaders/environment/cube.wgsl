// environment/cube.wgsl: twin of lumo-core/src/environment/cube.rs. Faces in
// Vulkan/KTX2 order (+X, −X, +Y, −Y, +Z, −Z, tags CUBE_FACE_* from the
// prelude) with the Vulkan face coordinate table (spec §16.5.4):
// s = ½(sc/|ma| + 1), t = ½(tc/|ma| + 1), t growing down the face image.

// Unit-less direction through face coordinates (sc, tc) ∈ [−1, 1]².
fn cube_face_dir(face: u32, sc: f32, tc: f32) -> vec3<f32> {
    switch face {
        case CUBE_FACE_POS_X: {
            return vec3<f32>(1.0, -tc, -sc);
        }
        case CUBE_FACE_NEG_X: {
            return vec3<f32>(-1.0, -tc, sc);
        }
        case CUBE_FACE_POS_Y: {
            return vec3<f32>(sc, 1.0, tc);
        }
        case CUBE_FACE_NEG_Y: {
            return vec3<f32>(sc, -1.0, -tc);
        }
        case CUBE_FACE_POS_Z: {
            return vec3<f32>(sc, -tc, 1.0);
        }
        default: {
            return vec3<f32>(-sc, -tc, -1.0);
        }
    }
}

// A face and the coordinates (s, t) ∈ [0, 1]² on it.
struct CubeCoord {
    face: u32,
    st: vec2<f32>,
}

// Direction → (face, (s, t)).
fn cube_dir_to_face(d: vec3<f32>) -> CubeCoord {
    let a = abs(d);
    var face: u32;
    var ma: f32;
    var sc: f32;
    var tc: f32;
    if a.x >= a.y && a.x >= a.z {
        ma = a.x;
        tc = -d.y;
        if d.x >= 0.0 {
            face = CUBE_FACE_POS_X;
            sc = -d.z;
        } else {
            face = CUBE_FACE_NEG_X;
            sc = d.z;
        }
    } else if a.y >= a.z {
        ma = a.y;
        sc = d.x;
        if d.y >= 0.0 {
            face = CUBE_FACE_POS_Y;
            tc = d.z;
        } else {
            face = CUBE_FACE_NEG_Y;
            tc = -d.z;
        }
    } else {
        ma = a.z;
        tc = -d.y;
        if d.z >= 0.0 {
            face = CUBE_FACE_POS_Z;
            sc = d.x;
        } else {
            face = CUBE_FACE_NEG_Z;
            sc = -d.x;
        }
    }
    let inv = 1.0 / max(ma, 1e-30f);
    return CubeCoord(face, vec2<f32>(0.5 * (sc * inv + 1.0), 0.5 * (tc * inv + 1.0)));
}
