//! The science core knows nothing of HTTP, databases, the command line or
//! thread pools: its normal dependency tree, as `cargo metadata` resolves it
//! for the whole workspace, holds none of the shells' crates. Checked here
//! so that the invariant is the compiler's and the resolver's, not a
//! convention.

use serde_json::Value;
use std::collections::{BTreeSet, HashMap};
use std::process::Command;

/// Crates that belong to the shells (HTTP service, store, CLI, batch
/// runner), never to the core.
const SHELL_CRATES: &[&str] = &[
    "tokio",
    "axum",
    "tower",
    "tower-http",
    "hyper",
    "rusqlite",
    "clap",
    "rayon",
    "indicatif",
    "tracing-subscriber",
    "anyhow",
];

/// The workspace's resolved dependency graph: package id → (name, normal
/// dependencies' ids).
fn resolved_graph() -> (HashMap<String, (String, Vec<String>)>, String) {
    let manifest = concat!(env!("CARGO_MANIFEST_DIR"), "/../Cargo.toml");
    let output = Command::new(env!("CARGO"))
        .args([
            "metadata",
            "--format-version",
            "1",
            "--manifest-path",
            manifest,
        ])
        .output()
        .expect("cargo metadata runs");
    assert!(
        output.status.success(),
        "cargo metadata: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let metadata: Value = serde_json::from_slice(&output.stdout).unwrap();
    let names: HashMap<&str, &str> = metadata["packages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p["id"].as_str().unwrap(), p["name"].as_str().unwrap()))
        .collect();
    let mut graph = HashMap::new();
    let mut core_id = None;
    for node in metadata["resolve"]["nodes"].as_array().unwrap() {
        let id = node["id"].as_str().unwrap().to_string();
        let name = names[id.as_str()].to_string();
        if name == "swayid-core" {
            core_id = Some(id.clone());
        }
        let normal: Vec<String> = node["deps"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|dep| {
                dep["dep_kinds"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .any(|kind| kind["kind"].is_null())
            })
            .map(|dep| dep["pkg"].as_str().unwrap().to_string())
            .collect();
        graph.insert(id, (name, normal));
    }
    (graph, core_id.expect("swayid-core is in the workspace"))
}

/// argmin's `Error` is built on anyhow (argmin 0.11, `argmin::core::Error`),
/// so anyhow reaches the core through argmin and argmin-math only; the
/// core's own code never names it. The check walks the tree once with and
/// once without argmin's subtree.
const ARGMIN: &[&str] = &["argmin", "argmin-math"];

/// Names of every package reachable from `root` through normal dependencies.
fn normal_closure(graph: &HashMap<String, (String, Vec<String>)>, root: &str) -> BTreeSet<String> {
    closure_avoiding(graph, root, &[])
}

/// [`normal_closure`], not descending into the packages named in `avoid`.
fn closure_avoiding(
    graph: &HashMap<String, (String, Vec<String>)>,
    root: &str,
    avoid: &[&str],
) -> BTreeSet<String> {
    let mut seen = BTreeSet::new();
    let mut names = BTreeSet::new();
    let mut stack = vec![root.to_string()];
    while let Some(id) = stack.pop() {
        if !seen.insert(id.clone()) {
            continue;
        }
        let (name, deps) = &graph[&id];
        names.insert(name.clone());
        if !avoid.contains(&name.as_str()) {
            stack.extend(deps.iter().cloned());
        }
    }
    names
}

#[test]
fn the_core_depends_on_no_shell_crate() {
    let (graph, core) = resolved_graph();
    let closure = normal_closure(&graph, &core);
    // The walk itself works: the core's own science dependencies are found.
    for expected in ["prts", "realfft", "nalgebra", "argmin", "serde"] {
        assert!(
            closure.contains(expected),
            "{expected} missing from {closure:?}"
        );
    }
    let shells: Vec<&str> = SHELL_CRATES
        .iter()
        .copied()
        .filter(|name| closure.contains(*name) && *name != "anyhow")
        .collect();
    assert!(
        shells.is_empty(),
        "swayid-core's normal dependency tree contains shell crates {shells:?}"
    );
    let without_argmin = closure_avoiding(&graph, &core, ARGMIN);
    assert!(
        !without_argmin.contains("anyhow"),
        "anyhow reaches swayid-core other than through argmin"
    );
}

#[test]
fn the_shell_package_does_depend_on_them() {
    // The same walk from the `swayid` package finds the shells' crates, so
    // the check above could fail.
    let (graph, _) = resolved_graph();
    let shell = graph
        .iter()
        .find(|(_, (name, _))| name == "swayid")
        .map(|(id, _)| id.clone())
        .unwrap();
    let closure = normal_closure(&graph, &shell);
    for name in ["tokio", "axum", "rusqlite", "clap", "swayid-core"] {
        assert!(closure.contains(name), "{name} missing from swayid's tree");
    }
}
