//! Compiles the C++ shim in `cpp/` against Debian's double-precision Bullet.
//!
//! Flags and libraries come from pkg-config `bullet-float64`, which defines
//! BT_USE_DOUBLE_PRECISION: compiling the shim without it against the float64
//! libraries would silently corrupt memory (btScalar would differ in size).

const MUJOCO_HINT: &str = "gaitlab's second engine needs Debian's MuJoCo 2.2.2: \
install the Debian package `libmujoco-dev` (sudo apt-get install -y libmujoco-dev)";

const INSTALL_HINT: &str = "gaitlab needs Bullet built in double precision: \
install the Debian packages `libbullet-dev pkg-config` \
(sudo apt-get install -y libbullet-dev pkg-config)";

/// The commit the binary is built from, and whether tracked files differed
/// from it then (`GAITLAB_COMMIT`, `GAITLAB_DIRTY`; "unknown" outside a git
/// checkout). Rerun when HEAD moves, not at every edit: the dirty flag is
/// the tree's at the build that last ran this script.
fn provenance() {
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let commit = git(&["rev-parse", "HEAD"]).unwrap_or_else(|| "unknown".into());
    let dirty = git(&["status", "--porcelain", "--untracked-files=no"])
        .map_or("unknown".to_string(), |s| (!s.is_empty()).to_string());
    println!("cargo:rustc-env=GAITLAB_COMMIT={commit}");
    println!("cargo:rustc-env=GAITLAB_DIRTY={dirty}");
    if let Some(head) = git(&["rev-parse", "--git-path", "HEAD"]) {
        println!("cargo:rerun-if-changed={head}");
        if let Some(r) = git(&["symbolic-ref", "-q", "HEAD"]) {
            if let Some(path) = git(&["rev-parse", "--git-path", &r]) {
                println!("cargo:rerun-if-changed={path}");
            }
        }
    }
}

fn main() {
    provenance();
    println!("cargo:rerun-if-changed=cpp/bullet_world.h");
    println!("cargo:rerun-if-changed=cpp/bullet_world.cc");
    println!("cargo:rerun-if-changed=src/sim/bridge.rs");
    println!("cargo:rerun-if-changed=cpp/mujoco_world.h");
    println!("cargo:rerun-if-changed=cpp/mujoco_world.cc");
    println!("cargo:rerun-if-changed=src/sim/mujoco/bridge.rs");

    let bullet = match pkg_config::Config::new()
        .atleast_version("3.0")
        .probe("bullet-float64")
    {
        Ok(lib) => lib,
        Err(err) => {
            // One clear line instead of a wall of compiler and linker errors.
            eprintln!("error: {INSTALL_HINT} ({err})");
            println!("cargo:warning={INSTALL_HINT}");
            std::process::exit(1);
        }
    };
    if !bullet.defines.contains_key("BT_USE_DOUBLE_PRECISION") {
        eprintln!("error: pkg-config bullet-float64 does not define BT_USE_DOUBLE_PRECISION; {INSTALL_HINT}");
        std::process::exit(1);
    }

    let mut build = cxx_build::bridge("src/sim/bridge.rs");
    build
        .file("cpp/bullet_world.cc")
        .std("c++17")
        .flag_if_supported("-Wno-unused-parameter")
        .flag_if_supported("-Wno-deprecated-copy")
        .flag_if_supported("-Wno-overloaded-virtual");
    for path in &bullet.include_paths {
        build.include(path);
    }
    for (key, value) in &bullet.defines {
        match value {
            Some(v) => build.define(key, v.as_str()),
            None => build.define(key, None),
        };
    }
    build.compile("gaitlab_bullet");
    mujoco();
}

/// The MuJoCo shim, against Debian's libmujoco (no pkg-config file: the
/// header under /usr/include and `-lmujoco`).
fn mujoco() {
    let header = std::path::Path::new("/usr/include/mujoco/mujoco.h");
    let text = std::fs::read_to_string(header).unwrap_or_default();
    if !text.contains("#define mjVERSION_HEADER 222") {
        eprintln!(
            "error: {MUJOCO_HINT} ({} {})",
            header.display(),
            if text.is_empty() {
                "is missing"
            } else {
                "is not version 2.2.2"
            }
        );
        println!("cargo:warning={MUJOCO_HINT}");
        std::process::exit(1);
    }
    cxx_build::bridge("src/sim/mujoco/bridge.rs")
        .file("cpp/mujoco_world.cc")
        .std("c++17")
        .compile("gaitlab_mujoco");
    println!("cargo:rustc-link-lib=mujoco");
}
