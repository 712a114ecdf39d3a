//! Reading the SVG plots the CLI and the service draw: texts with their
//! boxes (measured here with the embedded font's own advance widths through
//! ttf-parser), polylines, polygons, circles and rects by class.

/// A text and the box it covers on the page, in px.
#[derive(Debug, Clone)]
pub struct TextBox {
    pub text: String,
    pub class: String,
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
}

impl TextBox {
    pub fn overlaps(&self, other: &TextBox) -> bool {
        self.x0 < other.x1 && other.x0 < self.x1 && self.y0 < other.y1 && other.y0 < self.y1
    }
}

/// What a reader checks in a plot.
pub struct Svg {
    /// The text of every `<text>` element, trimmed.
    pub texts: Vec<String>,
    pub boxes: Vec<TextBox>,
    /// (stroke colour, number of points) of each polyline.
    pub polylines: Vec<(String, usize)>,
    pub circles: usize,
    /// (class, x, y, width, height) of each rect.
    pub rects: Vec<(String, f64, f64, f64, f64)>,
    /// Class of each polygon.
    pub polygons: Vec<String>,
    pub width: f64,
    pub height: f64,
}

fn number(node: roxmltree::Node, name: &str) -> f64 {
    node.attribute(name)
        .and_then(|v| v.parse().ok())
        .unwrap_or(0.0)
}

/// Width of `text` at `size` px: the sum of the glyphs' advances.
fn advance(face: &ttf_parser::Face, text: &str, size: f64) -> f64 {
    let per_em = f64::from(face.units_per_em());
    text.chars()
        .map(|c| {
            face.glyph_index(c)
                .and_then(|g| face.glyph_hor_advance(g))
                .map_or(per_em, f64::from)
        })
        .sum::<f64>()
        / per_em
        * size
}

fn text_box(face: &ttf_parser::Face, node: roxmltree::Node, text: &str) -> TextBox {
    let per_em = f64::from(face.units_per_em());
    let size = number(node, "font-size");
    let (x, y) = (number(node, "x"), number(node, "y"));
    let width = advance(face, text, size);
    let ascent = f64::from(face.ascender()) / per_em * size;
    let descent = -f64::from(face.descender()) / per_em * size;
    let start = match node.attribute("text-anchor").unwrap_or("start") {
        "middle" => -width / 2.0,
        "end" => -width,
        _ => 0.0,
    };
    let rotated = node
        .attribute("transform")
        .is_some_and(|t| t.starts_with("rotate(-90"));
    let (x0, y0, x1, y1) = if rotated {
        // rotate(−90) about (x, y): along the text is up the page.
        (x - ascent, y - start - width, x + descent, y - start)
    } else {
        (x + start, y - ascent, x + start + width, y + descent)
    };
    TextBox {
        text: text.to_string(),
        class: node.attribute("class").unwrap_or("").to_string(),
        x0,
        y0,
        x1,
        y1,
    }
}

impl Svg {
    /// Parses `text` as XML whose root is `<svg>`.
    pub fn parse(text: &str) -> Svg {
        let doc = roxmltree::Document::parse(text).expect("the SVG parses as XML");
        let root = doc.root_element();
        assert_eq!(root.tag_name().name(), "svg");
        let face = ttf_parser::Face::parse(swayid_core::plot::font::FONT_TTF, 0).unwrap();
        let nodes: Vec<_> = doc
            .descendants()
            .filter(|n| n.has_tag_name("text"))
            .collect();
        let texts: Vec<String> = nodes
            .iter()
            .map(|n| n.text().unwrap_or("").trim().to_string())
            .collect();
        let boxes = nodes
            .iter()
            .zip(&texts)
            .map(|(n, t)| text_box(&face, *n, t))
            .collect();
        let polylines = doc
            .descendants()
            .filter(|n| n.has_tag_name("polyline"))
            .map(|n| {
                (
                    n.attribute("stroke").unwrap_or("").to_string(),
                    n.attribute("points")
                        .unwrap_or("")
                        .split_whitespace()
                        .count(),
                )
            })
            .collect();
        let circles = doc
            .descendants()
            .filter(|n| n.has_tag_name("circle"))
            .count();
        let rects = doc
            .descendants()
            .filter(|n| n.has_tag_name("rect"))
            .map(|n| {
                (
                    n.attribute("class").unwrap_or("").to_string(),
                    number(n, "x"),
                    number(n, "y"),
                    number(n, "width"),
                    number(n, "height"),
                )
            })
            .collect();
        let polygons = doc
            .descendants()
            .filter(|n| n.has_tag_name("polygon"))
            .map(|n| n.attribute("class").unwrap_or("").to_string())
            .collect();
        Svg {
            texts,
            boxes,
            polylines,
            circles,
            rects,
            polygons,
            width: number(root, "width"),
            height: number(root, "height"),
        }
    }

    /// Boxes whose class starts with `class`.
    pub fn boxes_of(&self, class: &str) -> Vec<&TextBox> {
        self.boxes
            .iter()
            .filter(|b| b.class.starts_with(class))
            .collect()
    }

    /// Pairs of tick labels that overlap each other or an axis title.
    pub fn collisions(&self) -> Vec<(String, String)> {
        let ticks = self.boxes_of("tick");
        let titles = self.boxes_of("axis-title");
        let mut out = Vec::new();
        for (i, a) in ticks.iter().enumerate() {
            for b in ticks[i + 1..].iter().chain(titles.iter()) {
                if a.overlaps(b) {
                    out.push((a.text.clone(), b.text.clone()));
                }
            }
        }
        for (i, a) in titles.iter().enumerate() {
            for b in &titles[i + 1..] {
                if a.overlaps(b) {
                    out.push((a.text.clone(), b.text.clone()));
                }
            }
        }
        out
    }
}
