//! Test-only access to the shared data: `../shared` beside the project root, or `$AMCF_SHARED`.
//!
//! Every test of the workspace that reads the benchmarks or the fixtures finds them here. When
//! the data is missing, tests panic under CI (`CI=true`) and are skipped, with a message,
//! elsewhere.

use std::path::PathBuf;

/// Where the shared data should be: `$AMCF_SHARED`, else `../shared` beside the project root.
pub fn shared_root() -> PathBuf {
    match std::env::var_os("AMCF_SHARED") {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"),
    }
}

/// Whether the tests run under CI (`CI=true`), where missing data is an error.
pub fn under_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true")
}

/// `shared/<sub>` if it exists; otherwise a panic under CI, or `None` after printing why.
pub fn shared_path(sub: &str) -> Option<PathBuf> {
    let path = shared_root().join(sub);
    if path.exists() {
        return Some(path);
    }
    if under_ci() {
        panic!(
            "shared data not found at {} (set AMCF_SHARED)",
            path.display()
        );
    }
    eprintln!(
        "skipping: shared data not found at {} (set AMCF_SHARED)",
        path.display()
    );
    None
}

/// The shared data folder (it must hold `benchmarks/` and `fixtures/`), see [`shared_path`].
pub fn shared_dir() -> Option<PathBuf> {
    shared_path("benchmarks")?;
    shared_path("fixtures")?;
    Some(shared_root())
}

/// `shared/benchmarks/<name>`, see [`shared_path`].
pub fn benchmark_dir(name: &str) -> Option<PathBuf> {
    shared_path(&format!("benchmarks/{name}"))
}

/// A fixture's raw bytes and its JSON sidecar, e.g. `fixture("resize/r1_u8_150x150_to_148x148_input")`.
pub fn fixture(stem: &str) -> Option<(Vec<u8>, serde_json::Value)> {
    let dir = shared_path("fixtures")?;
    let json_path = dir.join(format!("{stem}.json"));
    let meta: serde_json::Value = serde_json::from_slice(
        &std::fs::read(&json_path).unwrap_or_else(|e| panic!("{}: {e}", json_path.display())),
    )
    .expect("fixture JSON");
    let file = meta["file"].as_str().expect("fixture JSON has `file`");
    let raw_path = json_path.with_file_name(file);
    let raw = std::fs::read(&raw_path).unwrap_or_else(|e| panic!("{}: {e}", raw_path.display()));
    Some((raw, meta))
}

/// The `shape` field of a fixture's JSON.
pub fn shape(meta: &serde_json::Value) -> Vec<usize> {
    meta["shape"]
        .as_array()
        .expect("shape")
        .iter()
        .map(|v| v.as_u64().expect("shape entry") as usize)
        .collect()
}

/// Little-endian f32 values.
pub fn f32s(raw: &[u8]) -> Vec<f32> {
    raw.chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect()
}

/// Little-endian f64 values.
pub fn f64s(raw: &[u8]) -> Vec<f64> {
    raw.chunks_exact(8)
        .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
        .collect()
}

/// A fixture as f32 values with its shape.
pub fn fixture_f32(stem: &str) -> Option<(Vec<f32>, Vec<usize>)> {
    let (raw, meta) = fixture(stem)?;
    Some((f32s(&raw), shape(&meta)))
}

/// A fixture as u8 values with its shape.
pub fn fixture_u8(stem: &str) -> Option<(Vec<u8>, Vec<usize>)> {
    let (raw, meta) = fixture(stem)?;
    Some((raw, shape(&meta)))
}

/// A fresh, empty temp folder unique to this process and `tag`.
pub fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("amcf-test-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create temp dir");
    d
}

/// A fresh temp folder, removed when dropped unless the thread is panicking (a failed test
/// leaves it for inspection).
#[derive(Debug)]
pub struct TestDir(PathBuf);

impl TestDir {
    /// A fresh, empty folder for `tag` (see [`temp_dir`]).
    pub fn new(tag: &str) -> Self {
        TestDir(temp_dir(tag))
    }
}

impl std::ops::Deref for TestDir {
    type Target = std::path::Path;
    fn deref(&self) -> &std::path::Path {
        &self.0
    }
}

impl Drop for TestDir {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// Frame size of the moving-square test sequence ([`square_frame`]).
pub const SQUARE_SIZE: (usize, usize) = (96, 72);

/// Frame `k` (0-based) of the moving-square test sequence: 96 x 72 packed RGB, a textured
/// background and a bright 16 x 16 square whose left column is `30 + 2k` (0-based), rows 26-41.
pub fn square_frame(k: usize) -> Vec<u8> {
    let (w, h) = SQUARE_SIZE;
    let mut data: Vec<u8> = (0..w * h * 3).map(|i| (40 + (i * 13) % 37) as u8).collect();
    let x0 = 30 + 2 * k;
    for y in 26..42 {
        for x in x0..x0 + 16 {
            let p = 3 * (y * w + x);
            data[p..p + 3].copy_from_slice(&[230, 60 + (x % 7) as u8 * 20, 40]);
        }
    }
    data
}

/// The square's box in frame `k` as a ground-truth row (1-based OTB): `x,27,16,16`.
pub fn square_box(k: usize) -> String {
    format!("{},27,16,16", 31 + 2 * k)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn little_endian_decoding() {
        assert_eq!(f32s(&[0, 0, 128, 63, 0, 0, 0, 192, 9]), vec![1.0, -2.0]);
        assert_eq!(f64s(&0.5f64.to_le_bytes()), vec![0.5]);
    }

    #[test]
    fn temp_dirs_are_fresh() {
        let d = temp_dir("fresh");
        std::fs::write(d.join("x"), b"1").unwrap();
        let again = temp_dir("fresh");
        assert_eq!(d, again);
        assert!(!again.join("x").exists());
        std::fs::remove_dir_all(again).unwrap();
        let kept = {
            let t = TestDir::new("drop");
            std::fs::write(t.join("y"), b"2").unwrap();
            t.to_path_buf()
        };
        assert!(!kept.exists(), "removed on drop");
    }
}
