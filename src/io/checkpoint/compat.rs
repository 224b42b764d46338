//! Whether a restart's config may continue a checkpoint's run (docs/checkpoints.md, "Config
//! compatibility"): what is written and how far the run goes may change, the physics may not.

use crate::io::config::Config;
use std::collections::BTreeMap;
use toml::Value;

/// Dotted keys (or key prefixes) a restart may change.
pub const FREE_KEYS: [&str; 5] = [
    "output",
    "checkpoint",
    "run.name",
    "run.description",
    "time.t_end",
];

fn is_free(key: &str) -> bool {
    FREE_KEYS
        .iter()
        .any(|f| key == *f || key.starts_with(&format!("{f}.")))
}

/// Every leaf of `t` by dotted key (arrays whole), values in TOML spelling.
fn flatten(prefix: &str, t: &toml::Table, out: &mut BTreeMap<String, String>) {
    for (k, v) in t {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            Value::Table(inner) => flatten(&key, inner, out),
            other => {
                out.insert(key, other.to_string());
            }
        }
    }
}

/// The physics keys in which `now` differs from `saved` (the checkpoint's config), each as
/// `key = now (checkpoint: saved)`. Resolved sections are compared, so two spellings of one
/// value are equal; a differing section is named by its raw keys that differ (or by the
/// section when only a default differs).
pub fn physics_differences(saved: &Config, now: &Config) -> Vec<String> {
    let mut time_s = saved.time.clone();
    let mut time_n = now.time.clone();
    time_s.t_end = 0.0;
    time_n.t_end = 0.0;
    let sections: [(&str, bool); 9] = [
        ("run.units", saved.run.units == now.run.units),
        ("domain", saved.domain == now.domain),
        ("fluid", saved.fluid == now.fluid),
        ("time", time_s == time_n),
        ("boundary", saved.boundary == now.boundary),
        ("solver", saved.solver == now.solver),
        ("structure", saved.structure == now.structure),
        ("ib", saved.ib == now.ib),
        ("amr", saved.amr == now.amr),
    ];
    let (mut a, mut b) = (BTreeMap::new(), BTreeMap::new());
    flatten("", &saved.effective, &mut a);
    flatten("", &now.effective, &mut b);
    let mut out = Vec::new();
    for (section, same) in sections {
        if same {
            continue;
        }
        let under = |k: &str| k == section || k.starts_with(&format!("{section}."));
        let mut keys: Vec<&String> = a.keys().chain(b.keys()).filter(|k| under(k)).collect();
        keys.sort();
        keys.dedup();
        let before = out.len();
        for k in keys {
            if is_free(k) {
                continue;
            }
            let (s, n) = (a.get(k), b.get(k));
            if s != n {
                let show = |v: Option<&String>| v.cloned().unwrap_or_else(|| "absent".into());
                out.push(format!("{k} = {} (checkpoint: {})", show(n), show(s)));
            }
        }
        if out.len() == before {
            out.push(format!("[{section}] (a default or derived value)"));
        }
    }
    out
}

/// `Err` naming every physics key in which `now` differs from the checkpoint's config text
/// `saved_toml` (validated again, relative files against `now.dir`).
pub fn check(saved_toml: &str, now: &Config) -> anyhow::Result<()> {
    let saved = Config::from_str_in(saved_toml, "the checkpoint's config", &now.dir, &[])
        .map_err(|e| anyhow::anyhow!("the checkpoint's config is no longer valid: {e}"))?;
    let diff = physics_differences(&saved, now);
    if diff.is_empty() {
        return Ok(());
    }
    anyhow::bail!(
        "the restart's config differs from the checkpoint's in keys that change the physics: \
         {}. Only {} may differ",
        diff.join(", "),
        FREE_KEYS
            .iter()
            .map(|k| if k.contains('.') {
                k.to_string()
            } else {
                format!("{k}.*")
            })
            .collect::<Vec<_>>()
            .join(", ")
    )
}
