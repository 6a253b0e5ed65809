//! Stanford PLY: ASCII, binary little-endian and binary big-endian. The `vertex` element's
//! `x`, `y`, `z` properties (any numeric type) and the `face` element's `vertex_indices` (or
//! `vertex_index`) list are read; every other element and property is read past.

use super::TextLines;
use crate::error::{Location, MeshError};
use crate::mesh::{check_face, check_finite};
use crate::repair::PolygonSoup;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &str) -> Option<Self> {
        Some(match name {
            "char" | "int8" => Self::I8,
            "uchar" | "uint8" => Self::U8,
            "short" | "int16" => Self::I16,
            "ushort" | "uint16" => Self::U16,
            "int" | "int32" => Self::I32,
            "uint" | "uint32" => Self::U32,
            "float" | "float32" => Self::F32,
            "double" | "float64" => Self::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Self::I8 | Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::U32 | Self::F32 => 4,
            Self::F64 => 8,
        }
    }

    fn is_integer(self) -> bool {
        !matches!(self, Self::F32 | Self::F64)
    }
}

#[derive(Debug, Clone, Copy)]
enum PropertyKind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Debug, Clone)]
struct Property {
    name: String,
    kind: PropertyKind,
}

#[derive(Debug, Clone)]
struct Element {
    name: String,
    count: usize,
    properties: Vec<Property>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Encoding {
    Ascii,
    LittleEndian,
    BigEndian,
}

/// Parses the bytes of a PLY file; `at` names the file in errors.
pub fn parse_ply(bytes: &[u8], at: &Location) -> Result<PolygonSoup, MeshError> {
    let (header_text, body_start) = split_header(bytes, at)?;
    let (encoding, elements, n_header_lines) = parse_header(header_text, at)?;
    let mut source: Box<dyn ValueSource + '_> = match encoding {
        Encoding::Ascii => {
            let body = String::from_utf8_lossy(&bytes[body_start..]).into_owned();
            Box::new(AsciiSource::new(body, n_header_lines, at))
        }
        Encoding::LittleEndian | Encoding::BigEndian => Box::new(BinarySource {
            bytes,
            offset: body_start,
            little_endian: encoding == Encoding::LittleEndian,
            at,
        }),
    };

    let mut soup = PolygonSoup::new();
    let mut n_vertices_declared = None;
    let mut corners: Vec<u32> = Vec::new();
    for element in &elements {
        let is_vertex = element.name == "vertex";
        let is_face = element.name == "face";
        let xyz = if is_vertex {
            let xyz = ["x", "y", "z"].map(|n| element.properties.iter().position(|p| p.name == n));
            match xyz {
                [Some(x), Some(y), Some(z)] => Some([x, y, z]),
                _ => {
                    return Err(MeshError::Syntax {
                        at: at.clone(),
                        message: "the vertex element lacks an x, y or z property".into(),
                    });
                }
            }
        } else {
            None
        };
        let index_list = if is_face {
            let named = element
                .properties
                .iter()
                .position(|p| p.name == "vertex_indices" || p.name == "vertex_index");
            let any_list = element
                .properties
                .iter()
                .position(|p| matches!(p.kind, PropertyKind::List { .. }));
            match named.or(any_list) {
                Some(i) => Some(i),
                None => {
                    return Err(MeshError::Syntax {
                        at: at.clone(),
                        message: "the face element has no vertex_indices list".into(),
                    });
                }
            }
        } else {
            None
        };
        if is_vertex {
            n_vertices_declared = Some(element.count);
            soup.positions.reserve(element.count.min(bytes.len() / 3));
        }
        if is_face && n_vertices_declared.is_none() {
            return Err(MeshError::Unsupported {
                at: at.clone(),
                message: "the face element comes before the vertex element".into(),
            });
        }
        let n_vertices = n_vertices_declared.unwrap_or(0);

        for instance in 0..element.count {
            source.begin_instance(element, instance)?;
            let mut p = [0.0; 3];
            corners.clear();
            for (prop_idx, property) in element.properties.iter().enumerate() {
                match property.kind {
                    PropertyKind::Scalar(s) => {
                        let value = source.value(s)?;
                        if let Some(xyz) = xyz
                            && let Some(k) = xyz.iter().position(|&i| i == prop_idx)
                        {
                            p[k] = value;
                        }
                    }
                    PropertyKind::List { count, item } => {
                        let n = source.value(count)?;
                        if !(n >= 0.0 && n.fract() == 0.0) {
                            return Err(MeshError::Syntax {
                                at: source.location(),
                                message: format!("invalid list length {n}"),
                            });
                        }
                        let wanted = index_list == Some(prop_idx);
                        for _ in 0..n as usize {
                            let value = source.value(item)?;
                            if wanted {
                                corners.push(face_index(
                                    value,
                                    instance,
                                    n_vertices,
                                    &source.location(),
                                )?);
                            }
                        }
                    }
                }
            }
            if is_vertex {
                check_finite(p, instance, &source.location())?;
                soup.positions.push(p);
            }
            if is_face {
                check_face(&corners, instance, n_vertices, &source.location())?;
                soup.push_face(&corners);
            }
            source.end_instance()?;
        }
    }
    source.finish()?;
    Ok(soup)
}

fn face_index(
    value: f64,
    face_idx: usize,
    n_vertices: usize,
    at: &Location,
) -> Result<u32, MeshError> {
    if value.fract() != 0.0 || value < 0.0 || value >= n_vertices as f64 {
        return Err(MeshError::IndexOutOfRange {
            at: at.clone(),
            face_idx,
            vertex_idx: value as i64,
            n_vertices,
        });
    }
    Ok(value as u32)
}

/// Splits the file at the end of the `end_header` line.
fn split_header<'a>(bytes: &'a [u8], at: &Location) -> Result<(&'a str, usize), MeshError> {
    const MARKER: &[u8] = b"end_header";
    let Some(marker) = bytes.windows(MARKER.len()).position(|w| w == MARKER) else {
        return Err(MeshError::Syntax {
            at: at.clone(),
            message: "no 'end_header' line: not a PLY file, or its header is cut off".into(),
        });
    };
    let mut end = marker + MARKER.len();
    while end < bytes.len() && (bytes[end] == b' ' || bytes[end] == b'\t' || bytes[end] == b'\r') {
        end += 1;
    }
    if end < bytes.len() && bytes[end] == b'\n' {
        end += 1;
    }
    let header = std::str::from_utf8(&bytes[..marker]).map_err(|_| MeshError::Syntax {
        at: at.clone(),
        message: "the PLY header is not ASCII text".into(),
    })?;
    Ok((header, end))
}

fn parse_header(header: &str, at: &Location) -> Result<(Encoding, Vec<Element>, usize), MeshError> {
    let mut lines = TextLines::new(header);
    let syntax = |line: usize, message: String| MeshError::Syntax {
        at: at.at_line(line),
        message,
    };
    match lines.next_tokens() {
        Some((_, t)) if t == ["ply"] => {}
        _ => return Err(syntax(1, "expected 'ply' as the first line".into())),
    }
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    while let Some((line, tokens)) = lines.next_tokens() {
        match tokens[0] {
            "comment" | "obj_info" => {}
            "format" => {
                encoding = Some(match tokens.get(1).copied() {
                    Some("ascii") => Encoding::Ascii,
                    Some("binary_little_endian") => Encoding::LittleEndian,
                    Some("binary_big_endian") => Encoding::BigEndian,
                    other => {
                        return Err(syntax(line, format!("unknown PLY format {other:?}")));
                    }
                });
            }
            "element" => {
                let (Some(name), Some(count)) = (tokens.get(1), tokens.get(2)) else {
                    return Err(syntax(line, "expected 'element NAME COUNT'".into()));
                };
                let count = count
                    .parse::<usize>()
                    .map_err(|_| syntax(line, format!("invalid element count '{count}'")))?;
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    properties: Vec::new(),
                });
            }
            "property" => {
                let Some(element) = elements.last_mut() else {
                    return Err(syntax(line, "a property before any element".into()));
                };
                let type_of = |name: &str| {
                    Scalar::parse(name)
                        .ok_or_else(|| syntax(line, format!("unknown property type '{name}'")))
                };
                let kind_and_name = match tokens.as_slice() {
                    ["property", "list", count, item, name] => Some((
                        PropertyKind::List {
                            count: type_of(count)?,
                            item: type_of(item)?,
                        },
                        name,
                    )),
                    ["property", scalar, name] => {
                        Some((PropertyKind::Scalar(type_of(scalar)?), name))
                    }
                    _ => None,
                };
                let Some((kind, name)) = kind_and_name else {
                    return Err(syntax(
                        line,
                        format!("malformed property '{}'", tokens.join(" ")),
                    ));
                };
                if let PropertyKind::List { count, .. } = kind
                    && !count.is_integer()
                {
                    return Err(syntax(
                        line,
                        "a list's length must have an integer type".into(),
                    ));
                }
                element.properties.push(Property {
                    name: name.to_string(),
                    kind,
                });
            }
            other => return Err(syntax(line, format!("unknown header keyword '{other}'"))),
        }
    }
    let encoding = encoding.ok_or_else(|| syntax(1, "the header has no 'format' line".into()))?;
    if !elements.iter().any(|e| e.name == "vertex") {
        return Err(MeshError::Empty {
            at: at.clone(),
            what: "the header declares no vertex element".into(),
        });
    }
    if !elements.iter().any(|e| e.name == "face") {
        return Err(MeshError::Empty {
            at: at.clone(),
            what: "the header declares no face element".into(),
        });
    }
    Ok((encoding, elements, lines.last_line() + 1))
}

/// Where the values of elements come from.
trait ValueSource {
    fn begin_instance(&mut self, element: &Element, instance: usize) -> Result<(), MeshError>;
    fn value(&mut self, scalar: Scalar) -> Result<f64, MeshError>;
    fn end_instance(&mut self) -> Result<(), MeshError>;
    fn finish(&mut self) -> Result<(), MeshError>;
    fn location(&self) -> Location;
}

/// ASCII bodies: one element instance per line.
struct AsciiSource<'a> {
    lines: Vec<(usize, Vec<String>)>,
    next_line: usize,
    tokens: std::vec::IntoIter<String>,
    line: usize,
    at: &'a Location,
}

impl<'a> AsciiSource<'a> {
    fn new(body: String, n_header_lines: usize, at: &'a Location) -> Self {
        let mut text_lines = TextLines::new(&body);
        let mut lines = Vec::new();
        while let Some((line, tokens)) = text_lines.next_tokens() {
            lines.push((
                line + n_header_lines,
                tokens.iter().map(|t| t.to_string()).collect(),
            ));
        }
        Self {
            lines,
            next_line: 0,
            tokens: Vec::new().into_iter(),
            line: n_header_lines,
            at,
        }
    }
}

impl ValueSource for AsciiSource<'_> {
    fn begin_instance(&mut self, element: &Element, instance: usize) -> Result<(), MeshError> {
        let Some((line, tokens)) = self.lines.get_mut(self.next_line) else {
            return Err(MeshError::Truncated {
                at: self.at.at_line(self.line),
                what: if element.name == "face" {
                    "faces"
                } else {
                    "vertices"
                },
                expected: element.count,
                found: instance,
            });
        };
        self.line = *line;
        self.tokens = std::mem::take(tokens).into_iter();
        self.next_line += 1;
        Ok(())
    }

    fn value(&mut self, scalar: Scalar) -> Result<f64, MeshError> {
        let at = self.location();
        let Some(token) = self.tokens.next() else {
            return Err(MeshError::Syntax {
                at,
                message: "the line has fewer values than the element's properties".into(),
            });
        };
        let parsed = if scalar.is_integer() {
            token.parse::<i64>().ok().map(|v| v as f64)
        } else {
            token.parse::<f64>().ok()
        };
        parsed.ok_or_else(|| MeshError::Syntax {
            at,
            message: format!("expected a number of type {scalar:?}, found '{token}'"),
        })
    }

    fn end_instance(&mut self) -> Result<(), MeshError> {
        if self.tokens.len() > 0 {
            return Err(MeshError::Syntax {
                at: self.location(),
                message: format!(
                    "{} values more than the element's properties",
                    self.tokens.len()
                ),
            });
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), MeshError> {
        if let Some((line, _)) = self.lines.get(self.next_line) {
            return Err(MeshError::CountMismatch {
                at: self.at.at_line(*line),
                message: "data after the last element that the header announces".into(),
            });
        }
        Ok(())
    }

    fn location(&self) -> Location {
        self.at.at_line(self.line)
    }
}

/// Binary bodies, in either byte order.
struct BinarySource<'a> {
    bytes: &'a [u8],
    offset: usize,
    little_endian: bool,
    at: &'a Location,
}

impl ValueSource for BinarySource<'_> {
    fn begin_instance(&mut self, _element: &Element, _instance: usize) -> Result<(), MeshError> {
        Ok(())
    }

    fn value(&mut self, scalar: Scalar) -> Result<f64, MeshError> {
        let size = scalar.size();
        let Some(raw) = self.bytes.get(self.offset..self.offset + size) else {
            return Err(MeshError::Syntax {
                at: self.location(),
                message: format!(
                    "file ends early: {} bytes left where a {scalar:?} value is due",
                    self.bytes.len().saturating_sub(self.offset)
                ),
            });
        };
        self.offset += size;
        let mut buf = [0u8; 8];
        buf[..size].copy_from_slice(raw);
        if !self.little_endian {
            buf[..size].reverse();
        }
        Ok(match scalar {
            Scalar::I8 => buf[0] as i8 as f64,
            Scalar::U8 => buf[0] as f64,
            Scalar::I16 => i16::from_le_bytes([buf[0], buf[1]]) as f64,
            Scalar::U16 => u16::from_le_bytes([buf[0], buf[1]]) as f64,
            Scalar::I32 => i32::from_le_bytes([buf[0], buf[1], buf[2], buf[3]]) as f64,
            Scalar::U32 => u32::from_le_bytes([buf[0], buf[1], buf[2], buf[3]]) as f64,
            Scalar::F32 => f32::from_le_bytes([buf[0], buf[1], buf[2], buf[3]]) as f64,
            Scalar::F64 => f64::from_le_bytes(buf),
        })
    }

    fn end_instance(&mut self) -> Result<(), MeshError> {
        Ok(())
    }

    fn finish(&mut self) -> Result<(), MeshError> {
        let rest = &self.bytes[self.offset..];
        if rest.iter().any(|b| !b.is_ascii_whitespace()) {
            return Err(MeshError::CountMismatch {
                at: self.location(),
                message: format!(
                    "{} bytes after the last element that the header announces",
                    rest.len()
                ),
            });
        }
        Ok(())
    }

    fn location(&self) -> Location {
        self.at.at_byte(self.offset as u64)
    }
}
