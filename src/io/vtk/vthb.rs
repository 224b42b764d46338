//! The `.vthb` index of one output step: a `vtkOverlappingAMR` that lists every patch file of
//! every level, read by VTK's `vtkXMLUniformGridAMRReader` (ParaView's "VTK Hierarchical Box").

use bolus_amr::IBox;
use std::fmt::Write as _;

/// One patch file in the index.
#[derive(Clone, Debug, PartialEq)]
pub struct AmrBlock {
    /// Inclusive cell indices of the patch in its level's global index space.
    pub cells: IBox,
    /// Path of the `.vti`, relative to the directory of the `.vthb`, with `/` separators.
    pub file: String,
}

/// One refinement level of the index.
#[derive(Clone, Debug, PartialEq)]
pub struct AmrLevel {
    /// Cell size of the level per direction (run length units).
    pub spacing: [f64; 3],
    pub blocks: Vec<AmrBlock>,
}

/// Contents of a `.vthb`: the physical position of index 0 (shared by all levels, run length
/// units) and the levels from coarsest to finest.
#[derive(Clone, Debug, PartialEq)]
pub struct AmrIndex {
    pub origin: [f64; 3],
    pub levels: Vec<AmrLevel>,
}

impl AmrIndex {
    /// The index as a `vtkOverlappingAMR` XML document.
    pub fn to_xml(&self) -> String {
        let mut s = String::new();
        let v3 = |v: [f64; 3]| format!("{:?} {:?} {:?}", v[0], v[1], v[2]);
        s.push_str("<?xml version=\"1.0\"?>\n");
        s.push_str(
            "<VTKFile type=\"vtkOverlappingAMR\" version=\"1.1\" byte_order=\"LittleEndian\" \
             header_type=\"UInt64\">\n",
        );
        let _ = writeln!(
            s,
            "  <vtkOverlappingAMR origin=\"{}\" grid_description=\"XYZ\">",
            v3(self.origin)
        );
        for (l, level) in self.levels.iter().enumerate() {
            let _ = writeln!(
                s,
                "    <Block level=\"{l}\" spacing=\"{}\">",
                v3(level.spacing)
            );
            for (i, b) in level.blocks.iter().enumerate() {
                let c = &b.cells;
                let _ = writeln!(
                    s,
                    "      <DataSet index=\"{i}\" amr_box=\"{} {} {} {} {} {}\" file=\"{}\"/>",
                    c.lo[0],
                    c.hi[0],
                    c.lo[1],
                    c.hi[1],
                    c.lo[2],
                    c.hi[2],
                    xml_escape(&b.file)
                );
            }
            s.push_str("    </Block>\n");
        }
        s.push_str("  </vtkOverlappingAMR>\n</VTKFile>\n");
        s
    }
}

impl AmrIndex {
    /// The same levels and files as a `vtkMultiBlockDataSet` XML document (`.vtm`): block
    /// `l` (named `level l`) holds level `l`'s patch files as its datasets (named `patch p`).
    /// Placement comes from each `.vti`'s own origin and extent; the AMR `origin`, `spacing`
    /// and `amr_box` are not part of the format.
    pub fn to_multiblock_xml(&self) -> String {
        let mut s = String::new();
        s.push_str("<?xml version=\"1.0\"?>\n");
        s.push_str(
            "<VTKFile type=\"vtkMultiBlockDataSet\" version=\"1.0\" byte_order=\"LittleEndian\" \
             header_type=\"UInt64\">\n  <vtkMultiBlockDataSet>\n",
        );
        for (l, level) in self.levels.iter().enumerate() {
            let _ = writeln!(s, "    <Block index=\"{l}\" name=\"level {l}\">");
            for (i, b) in level.blocks.iter().enumerate() {
                let _ = writeln!(
                    s,
                    "      <DataSet index=\"{i}\" name=\"patch {i}\" file=\"{}\"/>",
                    xml_escape(&b.file)
                );
            }
            s.push_str("    </Block>\n");
        }
        s.push_str("  </vtkMultiBlockDataSet>\n</VTKFile>\n");
        s
    }
}

/// `s` with the five XML special characters replaced by entities, for attribute values.
pub(crate) fn xml_escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            c => o.push(c),
        }
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;
    use bolus_amr::IntVect;

    #[test]
    fn two_level_index_matches_the_skeleton_vtk_reads() {
        let idx = AmrIndex {
            origin: [0.0, -0.5, 1.0],
            levels: vec![
                AmrLevel {
                    spacing: [0.25, 0.25, 0.5],
                    blocks: vec![AmrBlock {
                        cells: IBox::new(IntVect::new(0, 0, 0), IntVect::new(3, 3, 1)),
                        file: "s_000001/L0/b0.vti".into(),
                    }],
                },
                AmrLevel {
                    spacing: [0.125, 0.125, 0.25],
                    blocks: vec![AmrBlock {
                        cells: IBox::new(IntVect::new(2, 2, 0), IntVect::new(5, 5, 3)),
                        file: "s_000001/L1/b0.vti".into(),
                    }],
                },
            ],
        };
        let xml = idx.to_xml();
        assert!(xml.contains(r#"<vtkOverlappingAMR origin="0.0 -0.5 1.0" grid_description="XYZ">"#));
        assert!(xml.contains(r#"<Block level="1" spacing="0.125 0.125 0.25">"#));
        assert!(
            xml.contains(r#"<DataSet index="0" amr_box="2 5 2 5 0 3" file="s_000001/L1/b0.vti"/>"#)
        );
        let vtm = idx.to_multiblock_xml();
        assert!(vtm.contains(r#"<VTKFile type="vtkMultiBlockDataSet" version="1.0""#));
        assert!(vtm.contains(
            "    <Block index=\"1\" name=\"level 1\">\n      <DataSet index=\"0\" \
             name=\"patch 0\" file=\"s_000001/L1/b0.vti\"/>\n    </Block>\n"
        ));
        assert_eq!(vtm.matches("<DataSet ").count(), 2);
    }

    #[test]
    fn escape_handles_specials() {
        assert_eq!(xml_escape(r#"a&b<c>"d'"#), "a&amp;b&lt;c&gt;&quot;d&apos;");
    }
}
