//! Build script: sets `cfg(motioncore_avx512)` when the compiler has the AVX-512 intrinsics
//! of `core::arch` (stable since Rust 1.89), so that `rust/src/lanes.rs` can use them on
//! AVX-512 targets while the crate still builds with its minimum Rust (1.85).

use std::process::Command;

fn main() {
    println!("cargo::rustc-check-cfg=cfg(motioncore_avx512)");
    println!("cargo:rerun-if-changed=build.rs");
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let minor = Command::new(rustc)
        .arg("--version")
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .and_then(|v| {
            v.split_whitespace()
                .nth(1)
                .and_then(|s| s.split('.').nth(1).map(str::to_owned))
        })
        .and_then(|m| m.parse::<u32>().ok());
    if minor.is_some_and(|m| m >= 89) {
        println!("cargo:rustc-cfg=motioncore_avx512");
    }
}
