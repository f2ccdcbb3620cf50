//! VTK XML files for ParaView: a two-dimensional field as `ImageData` (`.vti`), and a time series
//! of them as a `Collection` (`.pvd`), which ParaView opens as an animation.
//!
//! The `.vti` holds one `Float32` point array in ASCII (`format="ascii"`, every value printed as
//! the shortest decimal that reads back as the same f32), so any VTK reader, ParaView included,
//! opens it without a decompressor. Points run X1 fastest, then X2, as the grid's own `[ny, nx]`
//! row-major order; point (i, j) sits at Origin + (i dx, j dy, 0), `WholeExtent="0 nx-1 0 ny-1 0 0"`.
//! The file's `FieldData` holds `TimeValue` (the time ParaView shows for one file alone) and any
//! other scalars of the output.

use std::fmt::Write;

/// One `ImageData` point field on a grid of `n` = [nx, ny] points of `spacing` = [dx, dy].
#[derive(Clone, Copy, Debug)]
pub struct Image<'a> {
    /// points along X1, X2
    pub n: [usize; 2],
    /// the point spacing along X1, X2 (the third axis has one point, spacing 1)
    pub spacing: [f64; 2],
    /// the position of point (0, 0)
    pub origin: [f64; 2],
    /// the point array's name
    pub name: &'a str,
    /// its values, `[ny, nx]` row-major (X1 contiguous)
    pub values: &'a [f32],
    /// the time, written as the field data `TimeValue`
    pub time: f64,
    /// further field data: name and value
    pub scalars: &'a [(&'a str, f64)],
}

/// Values a line of the ASCII data array.
const PER_LINE: usize = 8;

/// `s` with the five XML specials escaped, for an attribute value.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// The `.vti` text of `image` into `out` (cleared first). `image.values` must hold nx ny values.
pub fn image_data(image: &Image<'_>, out: &mut String) {
    let [nx, ny] = image.n;
    assert_eq!(image.values.len(), nx * ny, "an ImageData of {nx} x {ny} points");
    let extent = format!("0 {} 0 {} 0 0", nx - 1, ny - 1);
    let [ox, oy] = image.origin;
    let [dx, dy] = image.spacing;
    out.clear();
    // writing into a String cannot fail
    let _ = write!(
        out,
        "<?xml version=\"1.0\"?>\n\
         <VTKFile type=\"ImageData\" version=\"0.1\" byte_order=\"LittleEndian\">\n\
         <ImageData WholeExtent=\"{extent}\" Origin=\"{ox} {oy} 0\" Spacing=\"{dx} {dy} 1\">\n\
         <FieldData>\n"
    );
    for (name, v) in std::iter::once(&("TimeValue", image.time)).chain(image.scalars) {
        let _ = writeln!(
            out,
            "<DataArray type=\"Float64\" Name=\"{}\" NumberOfTuples=\"1\" format=\"ascii\">{v}</DataArray>",
            escape(name)
        );
    }
    let name = escape(image.name);
    let _ = write!(
        out,
        "</FieldData>\n\
         <Piece Extent=\"{extent}\">\n\
         <PointData Scalars=\"{name}\">\n\
         <DataArray type=\"Float32\" Name=\"{name}\" NumberOfComponents=\"1\" format=\"ascii\">\n"
    );
    for line in image.values.chunks(PER_LINE) {
        for (k, v) in line.iter().enumerate() {
            let sep = if k + 1 == line.len() { '\n' } else { ' ' };
            let _ = write!(out, "{v}{sep}");
        }
    }
    out.push_str("</DataArray>\n</PointData>\n<CellData>\n</CellData>\n</Piece>\n</ImageData>\n</VTKFile>\n");
}

/// The `.pvd` text of a series: each file (relative to the `.pvd`) at its time, in order.
pub fn collection(series: &[(f64, String)]) -> String {
    let mut out = String::from(
        "<?xml version=\"1.0\"?>\n\
         <VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n\
         <Collection>\n",
    );
    for (t, file) in series {
        let _ = writeln!(
            out,
            "<DataSet timestep=\"{t}\" group=\"\" part=\"0\" file=\"{}\"/>",
            escape(file)
        );
    }
    out.push_str("</Collection>\n</VTKFile>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_print_as_the_shortest_decimals_that_read_back_exactly() {
        let values: Vec<f32> = (0..6).map(|i| 0.9 + i as f32 * 1e-7).collect();
        let image = Image {
            n: [3, 2],
            spacing: [0.25, 0.5],
            origin: [0.0, 0.0],
            name: "lambda3",
            values: &values,
            time: 1.5,
            scalars: &[("E", 0.75)],
        };
        let mut text = String::new();
        image_data(&image, &mut text);
        assert!(
            text.contains("WholeExtent=\"0 2 0 1 0 0\" Origin=\"0 0 0\" Spacing=\"0.25 0.5 1\""),
            "{text}"
        );
        assert!(
            text.contains("Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">1.5<"),
            "{text}"
        );
        assert!(
            text.contains("Name=\"E\" NumberOfTuples=\"1\" format=\"ascii\">0.75<"),
            "{text}"
        );
        let start = text.find("format=\"ascii\">\n").unwrap() + 16;
        let end = text[start..].find("</DataArray>").unwrap() + start;
        let back: Vec<f32> = text[start..end]
            .split_whitespace()
            .map(|v| v.parse().unwrap())
            .collect();
        assert_eq!(back, values);
    }

    #[test]
    fn a_collection_lists_each_file_at_its_time_escaped() {
        let pvd = collection(&[(0.0, "a_00000.vti".to_string()), (0.25, "a&b_00001.vti".to_string())]);
        assert!(pvd.contains("<DataSet timestep=\"0\" group=\"\" part=\"0\" file=\"a_00000.vti\"/>"));
        assert!(pvd.contains("<DataSet timestep=\"0.25\" group=\"\" part=\"0\" file=\"a&amp;b_00001.vti\"/>"));
        assert_eq!(escape("<'\">"), "&lt;&apos;&quot;&gt;");
    }
}
