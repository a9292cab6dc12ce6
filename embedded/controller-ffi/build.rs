//! Sets `cascade_vsqrt` on hard-float ARM targets (`…eabihf`: VFPv2 or later, whose every
//! version has `VSQRT.F32`), where `src/sqrt.rs` gives the DG unit's front end the FPU's
//! square root instead of libm's software one (the same correctly rounded bits).

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let target = std::env::var("TARGET").unwrap_or_default();
    if target.starts_with("thumbv7em") && target.ends_with("eabihf")
        || target.starts_with("thumbv8m.main") && target.ends_with("eabihf")
    {
        println!("cargo:rustc-cfg=cascade_vsqrt");
    }
}
