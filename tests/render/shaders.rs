//! Every shader under `shaders/` parses and validates with naga: a broken shader
//! fails here without a GPU.

use crate::common;

#[test]
fn every_wgsl_shader_validates() {
    let dir = common::repo_path("shaders");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("wgsl") {
            continue;
        }
        let src = std::fs::read_to_string(&path).unwrap();
        let module = naga::front::wgsl::parse_str(&src)
            .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.emit_to_string(&src)));
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::all(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{}: {e:?}", path.display()));
        count += 1;
    }
    assert!(
        count >= 2,
        "expected the mesh and line shaders, found {count}"
    );
}

#[test]
fn a_broken_shader_is_caught() {
    let src = "@vertex fn vs_main() -> @builtin(position) vec4<f32> { return vec3<f32>(0.0); }";
    let parsed = naga::front::wgsl::parse_str(src);
    let bad = match parsed {
        Err(_) => true,
        Ok(m) => naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::all(),
        )
        .validate(&m)
        .is_err(),
    };
    assert!(bad, "a type error must be reported");
}
