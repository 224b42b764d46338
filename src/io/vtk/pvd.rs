//! ParaView `.pvd` time series: a `<Collection>` of per-step files with their times.

use super::vthb::xml_escape;
use crate::io::atomic::write_atomic;
use std::io;
use std::path::{Path, PathBuf};

/// One `<DataSet>` of a `.pvd`: a file holding part `part` of the step at `time`.
#[derive(Clone, Debug, PartialEq)]
pub struct PvdEntry {
    /// Simulation time (run time units).
    pub time: f64,
    /// ParaView's `part` attribute: the steps' datasets with the same part form one series
    /// (bolus: 0 the Eulerian grid, 1 the structure).
    pub part: u32,
    /// Path relative to the `.pvd`'s directory, `/`-separated.
    pub file: String,
}

/// A `.pvd` collection kept in memory and rewritten whole (atomically) after every push, so a
/// run interrupted at any point leaves a valid series of the steps written so far.
#[derive(Clone, Debug)]
pub struct PvdSeries {
    path: PathBuf,
    entries: Vec<PvdEntry>,
}

impl PvdSeries {
    /// An empty series to be written at `path` (nothing is written before the first push).
    pub fn new(path: PathBuf) -> Self {
        PvdSeries {
            path,
            entries: Vec::new(),
        }
    }

    /// A series to be written at `path` that already lists `entries` (a restart's, from its
    /// checkpoint); nothing is written before the next push.
    pub fn with_entries(path: PathBuf, entries: Vec<PvdEntry>) -> Self {
        PvdSeries { path, entries }
    }

    /// The series stored at `path` by an earlier run, keeping the entries with time `<= t_max`
    /// (a restart at `t_max` drops the later ones it will write again). A missing file gives an
    /// empty series; the file is not rewritten until the next push.
    pub fn resume(path: PathBuf, t_max: f64) -> io::Result<Self> {
        let mut s = PvdSeries::new(path);
        match std::fs::read_to_string(&s.path) {
            Ok(text) => {
                s.entries = parse_entries(&text)
                    .into_iter()
                    .filter(|e| e.time <= t_max)
                    .collect();
            }
            Err(e) if e.kind() == io::ErrorKind::NotFound => {}
            Err(e) => return Err(e),
        }
        Ok(s)
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Every entry, in the order pushed.
    pub fn entries(&self) -> &[PvdEntry] {
        &self.entries
    }

    /// Add the step at simulation `time` (run time units) stored in the single file `file`
    /// (part 0), a path relative to the `.pvd`'s directory, and rewrite the `.pvd`.
    pub fn push(&mut self, time: f64, file: PathBuf) -> io::Result<()> {
        self.push_parts(time, &[file])
    }

    /// Add the step at `time` whose parts are `files` (file `i` is part `i`, e.g. the grid's
    /// `.vthb` and the structure's `.vtp`) and rewrite the `.pvd` once, so the series never
    /// lists one part of a step without the others. Pushing a file already listed replaces
    /// its entry.
    pub fn push_parts(&mut self, time: f64, files: &[PathBuf]) -> io::Result<()> {
        for (part, file) in files.iter().enumerate() {
            let file = portable(file);
            self.entries.retain(|e| e.file != file);
            self.entries.push(PvdEntry {
                time,
                part: part as u32,
                file,
            });
        }
        write_atomic(&self.path, self.to_xml().as_bytes())
    }

    /// The series as a `.pvd` document.
    pub fn to_xml(&self) -> String {
        let mut s = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" \
             byte_order=\"LittleEndian\">\n  <Collection>\n",
        );
        for e in &self.entries {
            s.push_str(&format!(
                "    <DataSet timestep=\"{:?}\" group=\"\" part=\"{}\" file=\"{}\"/>\n",
                e.time,
                e.part,
                xml_escape(&e.file)
            ));
        }
        s.push_str("  </Collection>\n</VTKFile>\n");
        s
    }
}

/// `p` with `/` separators, as VTK expects on every platform.
fn portable(p: &Path) -> String {
    p.components()
        .map(|c| c.as_os_str().to_string_lossy())
        .collect::<Vec<_>>()
        .join("/")
}

/// The entries of the `<DataSet .../>` elements this module writes (`part` 0 when absent).
fn parse_entries(text: &str) -> Vec<PvdEntry> {
    let mut out = Vec::new();
    for el in text.split("<DataSet ").skip(1) {
        let el = el.split('>').next().unwrap_or("");
        let (Some(t), Some(f)) = (attr(el, "timestep"), attr(el, "file")) else {
            continue;
        };
        let part = attr(el, "part").and_then(|p| p.parse().ok()).unwrap_or(0);
        if let Ok(time) = t.parse::<f64>() {
            out.push(PvdEntry {
                time,
                part,
                file: unescape(&f),
            });
        }
    }
    out
}

fn attr(el: &str, name: &str) -> Option<String> {
    let key = format!("{name}=\"");
    let at = el.find(&key)? + key.len();
    let len = el[at..].find('"')?;
    Some(el[at..at + len].to_string())
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::atomic::tests::TempDir;

    #[test]
    fn push_rewrites_a_complete_series_each_time() {
        let t = TempDir::new("pvd");
        let path = t.0.join("run.pvd");
        let mut s = PvdSeries::new(path.clone());
        assert!(!path.exists());
        s.push(0.0, "run_000000.vthb".into()).unwrap();
        let one = std::fs::read_to_string(&path).unwrap();
        assert!(
            one.contains(r#"<DataSet timestep="0.0" group="" part="0" file="run_000000.vthb"/>"#)
        );
        assert!(one.trim_end().ends_with("</VTKFile>"));
        s.push(0.1, "run_000010.vthb".into()).unwrap();
        let two = std::fs::read_to_string(&path).unwrap();
        assert_eq!(two.matches("<DataSet ").count(), 2);
        assert!(two.contains(r#"timestep="0.1""#));
    }

    #[test]
    fn a_step_of_two_parts_is_listed_together_and_resumes() {
        let t = TempDir::new("pvd");
        let path = t.0.join("run.pvd");
        let mut s = PvdSeries::new(path.clone());
        for (k, time) in [0.0, 0.25].iter().enumerate() {
            let files = [
                PathBuf::from(format!("run_{k:06}.vthb")),
                PathBuf::from(format!("run_{k:06}.vtp")),
            ];
            s.push_parts(*time, &files).unwrap();
        }
        let xml = std::fs::read_to_string(&path).unwrap();
        assert!(
            xml.contains(r#"<DataSet timestep="0.25" group="" part="1" file="run_000001.vtp"/>"#)
        );
        assert!(
            xml.contains(r#"<DataSet timestep="0.25" group="" part="0" file="run_000001.vthb"/>"#)
        );
        let r = PvdSeries::resume(path, 0.0).unwrap();
        assert_eq!(
            r.entries(),
            &[
                PvdEntry {
                    time: 0.0,
                    part: 0,
                    file: "run_000000.vthb".into()
                },
                PvdEntry {
                    time: 0.0,
                    part: 1,
                    file: "run_000000.vtp".into()
                }
            ]
        );
    }

    #[test]
    fn resume_keeps_earlier_steps_and_pushing_same_file_replaces() {
        let t = TempDir::new("pvd");
        let path = t.0.join("run.pvd");
        let mut s = PvdSeries::new(path.clone());
        for (i, time) in [0.0, 0.5, 1.0].iter().enumerate() {
            s.push(*time, format!("a&b_{i}.vthb").into()).unwrap();
        }
        let mut r = PvdSeries::resume(path.clone(), 0.5).unwrap();
        let got: Vec<(f64, &str)> = r
            .entries()
            .iter()
            .map(|e| (e.time, e.file.as_str()))
            .collect();
        assert_eq!(got, [(0.0, "a&b_0.vthb"), (0.5, "a&b_1.vthb")]);
        r.push(0.5, "a&b_1.vthb".into()).unwrap();
        assert_eq!(r.entries().len(), 2);
        assert!(PvdSeries::resume(t.0.join("none.pvd"), 1.0)
            .unwrap()
            .entries()
            .is_empty());
    }
}
