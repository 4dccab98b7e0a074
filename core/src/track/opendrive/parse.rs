//! XML to the subset of the OpenDRIVE model the circuit needs: roads with their links,
//! plan view, elevation, lane offset and lane sections. Everything else is ignored; anything
//! malformed in what is read is an error naming the element and its line.

use super::error::TrackError;
use super::geometry::{PlanGeometry, Shape};
use super::poly3::{Poly3, Poly3Series};
use roxmltree::{Document, Node};

/// Which end of a linked road the link enters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactPoint {
    Start,
    End,
}

/// A road-to-road link (`<predecessor>` or `<successor>` of a road).
#[derive(Debug, Clone, PartialEq)]
pub struct RoadLink {
    pub road_id: String,
    pub contact: ContactPoint,
    /// Where the link is written, for error messages.
    pub location: String,
}

/// One lane of a lane section; widths are relative to the section's start.
#[derive(Debug, Clone, PartialEq)]
pub struct Lane {
    pub id: i32,
    pub kind: String,
    pub width: Poly3Series,
}

#[derive(Debug, Clone, PartialEq)]
pub struct LaneSection {
    pub s0: f64,
    /// Left lanes ordered from the centre outwards (ids 1, 2, ...).
    pub left: Vec<Lane>,
    /// Right lanes ordered from the centre outwards (ids -1, -2, ...).
    pub right: Vec<Lane>,
    pub location: String,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Road {
    pub id: String,
    pub name: String,
    pub length: f64,
    pub predecessor: Option<RoadLink>,
    pub successor: Option<RoadLink>,
    pub geometries: Vec<PlanGeometry>,
    pub elevation: Poly3Series,
    pub lane_offset: Poly3Series,
    pub lane_sections: Vec<LaneSection>,
    pub location: String,
}

/// The parsed file.
#[derive(Debug, Clone, PartialEq)]
pub struct OpenDrive {
    pub name: String,
    pub roads: Vec<Road>,
}

/// The longest road, and the longest loop, a track file may declare (m): the longest circuits
/// raced are about 25 km; a length beyond this is a corrupt file, and sampling it every 0.5 m
/// would take more memory than the machine has.
pub const MAX_LENGTH: f64 = 100_000.0;

/// Byte offsets of the starts of lines, so that an element's line is a binary search. (The
/// XML parser's own `text_pos_at` counts from the start of the text on every call, which made
/// loading quadratic in the file's size.)
struct LineIndex(Vec<usize>);

impl LineIndex {
    fn new(text: &str) -> Self {
        let starts = std::iter::once(0)
            .chain(
                text.bytes()
                    .enumerate()
                    .filter(|(_, b)| *b == b'\n')
                    .map(|(i, _)| i + 1),
            )
            .collect();
        LineIndex(starts)
    }

    /// The 1-based line of a byte offset.
    fn line(&self, offset: usize) -> usize {
        self.0.partition_point(|&start| start <= offset)
    }
}

struct Ctx<'a> {
    lines: LineIndex,
    source: &'a str,
}

impl Ctx<'_> {
    fn where_(&self, node: Node, road: Option<&str>) -> String {
        let row = self.lines.line(node.range().start);
        match road {
            Some(id) => format!(
                "line {row}: <{}> of road \"{}\"",
                node.tag_name().name(),
                id
            ),
            None => format!("line {row}: <{}>", node.tag_name().name()),
        }
    }

    fn err(&self, node: Node, road: Option<&str>, message: impl Into<String>) -> TrackError {
        TrackError::new(self.source, self.where_(node, road), message)
    }

    fn number(&self, node: Node, road: Option<&str>, attr: &str) -> Result<f64, TrackError> {
        let text = node
            .attribute(attr)
            .ok_or_else(|| self.err(node, road, format!("attribute \"{attr}\" is missing")))?;
        let value: f64 = text.trim().parse().map_err(|_| {
            self.err(
                node,
                road,
                format!("attribute \"{attr}\" is not a number: \"{text}\""),
            )
        })?;
        if !value.is_finite() {
            return Err(self.err(
                node,
                road,
                format!("attribute \"{attr}\" is not finite: \"{text}\""),
            ));
        }
        Ok(value)
    }

    fn number_or(
        &self,
        node: Node,
        road: Option<&str>,
        attr: &str,
        default: f64,
    ) -> Result<f64, TrackError> {
        if node.has_attribute(attr) {
            self.number(node, road, attr)
        } else {
            Ok(default)
        }
    }

    fn poly3(
        &self,
        node: Node,
        road: &str,
        s_attr: &str,
        coeffs: [&str; 4],
    ) -> Result<Poly3, TrackError> {
        Ok(Poly3 {
            s0: self.number(node, Some(road), s_attr)?,
            a: self.number_or(node, Some(road), coeffs[0], 0.0)?,
            b: self.number_or(node, Some(road), coeffs[1], 0.0)?,
            c: self.number_or(node, Some(road), coeffs[2], 0.0)?,
            d: self.number_or(node, Some(road), coeffs[3], 0.0)?,
        })
    }

    /// The `tag` records under `parent`, in order, each checked against `bound` over the
    /// stretch it is valid for (to the next record's start, the last one to `end`).
    fn series(
        &self,
        parent: Option<Node>,
        tag: &str,
        road: &str,
        s_attr: &str,
        (end, bound): (f64, &Bound),
    ) -> Result<Poly3Series, TrackError> {
        let Some(parent) = parent else {
            return Ok(Poly3Series::default());
        };
        let nodes: Vec<Node> = children(parent, tag).collect();
        let mut records: Vec<Poly3> = Vec::new();
        for (i, &node) in nodes.iter().enumerate() {
            let p = self.poly3(node, road, s_attr, ["a", "b", "c", "d"])?;
            let next = nodes
                .get(i + 1)
                .and_then(|n| n.attribute(s_attr)?.trim().parse::<f64>().ok());
            let len = next.unwrap_or(end).min(end) - p.s0;
            bound
                .check(&p, len)
                .map_err(|e| self.err(node, Some(road), e))?;
            if let Some(last) = records.last() {
                let last: &Poly3 = last;
                if p.s0 < last.s0 {
                    return Err(self.err(
                        node,
                        Some(road),
                        format!(
                            "records are out of order: {s_attr}={} comes after {s_attr}={}",
                            p.s0, last.s0
                        ),
                    ));
                }
            }
            records.push(p);
        }
        Ok(Poly3Series(records))
    }
}

/// How large a record's value and slope may be: beyond these a file is not a circuit a car
/// can drive (a lane 1e100 m wide took seconds and half a gigabyte to sample before the loop
/// check blamed the wrong thing; an elevation of 1e300 kept the car from moving).
pub struct Bound {
    what: &'static str,
    unit: &'static str,
    max_value: f64,
    max_slope: f64,
}

/// A lane at most 50 m wide (the widest paved circuits are about 25 m).
pub const LANE_WIDTH: Bound = Bound {
    what: "lane width",
    unit: "m",
    max_value: 50.0,
    max_slope: 10.0,
};
/// The lane centre at most 100 m from the reference line.
pub const LANE_OFFSET: Bound = Bound {
    what: "lane offset",
    unit: "m",
    max_value: 100.0,
    max_slope: 10.0,
};
/// Elevation within 10 km of the datum and grades of at most 100 % (45 degrees; the steepest
/// circuits climb about 20 %).
pub const ELEVATION: Bound = Bound {
    what: "elevation",
    unit: "m",
    max_value: 10_000.0,
    max_slope: 1.0,
};

impl Bound {
    fn check(&self, p: &Poly3, len: f64) -> Result<(), String> {
        let value = p.max_abs_value(len);
        if value > self.max_value {
            return Err(format!(
                "{} reaches {value:e} {} within s={}..{} (at most {} {})",
                self.what,
                self.unit,
                p.s0,
                p.s0 + len.max(0.0),
                self.max_value,
                self.unit
            ));
        }
        let slope = p.max_abs_slope(len);
        if slope > self.max_slope {
            return Err(format!(
                "{} changes by {slope:e} {} per m within s={}..{} (at most {})",
                self.what,
                self.unit,
                p.s0,
                p.s0 + len.max(0.0),
                self.max_slope
            ));
        }
        Ok(())
    }
}

fn children<'a, 'i>(node: Node<'a, 'i>, tag: &'a str) -> impl Iterator<Item = Node<'a, 'i>> {
    node.children()
        .filter(move |c| c.is_element() && c.tag_name().name() == tag)
}

fn child<'a, 'i>(node: Node<'a, 'i>, tag: &'a str) -> Option<Node<'a, 'i>> {
    children(node, tag).next()
}

/// Parses the text of an `.xodr` file. `source` names it in errors.
pub fn parse(source: &str, text: &str) -> Result<OpenDrive, TrackError> {
    let doc = Document::parse(text).map_err(|e| {
        // The XML parser gives no position for a file that ends too soon: its end is where.
        let (location, what) = match e {
            roxmltree::Error::UnexpectedEndOfStream => (
                format!("line {}", LineIndex::new(text).line(text.len())),
                "the file ends before its elements are closed (cut short?)".to_string(),
            ),
            _ => {
                let pos = e.pos();
                (
                    format!("line {}, column {}", pos.row, pos.col),
                    e.to_string(),
                )
            }
        };
        TrackError::new(
            source,
            location,
            format!("not a well-formed XML document: {what}"),
        )
    })?;
    let ctx = Ctx {
        lines: LineIndex::new(text),
        source,
    };
    let root = doc.root_element();
    if root.tag_name().name() != "OpenDRIVE" {
        return Err(ctx.err(root, None, "the root element must be <OpenDRIVE>"));
    }
    let name = child(root, "header")
        .and_then(|h| h.attribute("name"))
        .unwrap_or("")
        .to_owned();
    let mut roads: Vec<Road> = Vec::new();
    let mut ids = std::collections::HashMap::new();
    for node in children(root, "road") {
        let road = parse_road(&ctx, node)?;
        if let Some(&first) = ids.get(road.id.as_str()) {
            let first: &Road = &roads[first];
            return Err(ctx.err(
                node,
                Some(&road.id),
                format!(
                    "road id \"{}\" is used twice (first at {})",
                    road.id,
                    first.location.split(':').next().unwrap_or("")
                ),
            ));
        }
        ids.insert(road.id.clone(), roads.len());
        roads.push(road);
    }
    if roads.is_empty() {
        return Err(ctx.err(root, None, "the file has no <road>"));
    }
    Ok(OpenDrive { name, roads })
}

fn parse_road(ctx: &Ctx, node: Node) -> Result<Road, TrackError> {
    let id = node
        .attribute("id")
        .ok_or_else(|| ctx.err(node, None, "attribute \"id\" is missing"))?
        .to_owned();
    let rid = Some(id.as_str());
    let length = ctx.number(node, rid, "length")?;
    if length <= 0.0 {
        return Err(ctx.err(node, rid, format!("length must be positive, got {length}")));
    }
    if length > MAX_LENGTH {
        return Err(ctx.err(
            node,
            rid,
            format!("length {length} m is longer than any circuit (at most {MAX_LENGTH} m)"),
        ));
    }
    if let Some(j) = node.attribute("junction")
        && j.trim() != "-1"
    {
        return Err(ctx.err(
            node,
            rid,
            format!("belongs to junction \"{j}\"; junctions are not supported (a circuit is one loop of roads)"),
        ));
    }
    let (mut predecessor, mut successor) = (None, None);
    if let Some(link) = child(node, "link") {
        predecessor = child(link, "predecessor")
            .map(|n| parse_link(ctx, n, &id))
            .transpose()?;
        successor = child(link, "successor")
            .map(|n| parse_link(ctx, n, &id))
            .transpose()?;
    }
    let plan_view =
        child(node, "planView").ok_or_else(|| ctx.err(node, rid, "has no <planView>"))?;
    let mut geometries = Vec::new();
    for g in children(plan_view, "geometry") {
        let geometry = parse_geometry(ctx, g, &id)?;
        // Checked before anything is sampled: the plan view must cover the road, no more.
        if geometry.s0 < -1.0 || geometry.s0 + geometry.length > length + 1.0 {
            return Err(ctx.err(
                g,
                rid,
                format!(
                    "geometry from s={} of length {} lies outside the road's length {length}",
                    geometry.s0, geometry.length
                ),
            ));
        }
        geometries.push(geometry);
    }
    if geometries.is_empty() {
        return Err(ctx.err(plan_view, rid, "has no <geometry>"));
    }
    let elevation = ctx.series(
        child(node, "elevationProfile"),
        "elevation",
        &id,
        "s",
        (length, &ELEVATION),
    )?;
    let lanes = child(node, "lanes").ok_or_else(|| ctx.err(node, rid, "has no <lanes>"))?;
    let lane_offset = ctx.series(Some(lanes), "laneOffset", &id, "s", (length, &LANE_OFFSET))?;
    let mut lane_sections = Vec::new();
    let sections: Vec<Node> = children(lanes, "laneSection").collect();
    for (i, &section) in sections.iter().enumerate() {
        // A section runs to the next one's start (widths are offsets from its own start).
        let start = |n: Node| n.attribute("s").and_then(|t| t.trim().parse::<f64>().ok());
        let end = sections
            .get(i + 1)
            .and_then(|&n| start(n))
            .unwrap_or(length);
        let span = end - start(section).unwrap_or(0.0);
        lane_sections.push(parse_lane_section(ctx, section, &id, span)?);
    }
    if lane_sections.is_empty() {
        return Err(ctx.err(lanes, rid, "has no <laneSection>"));
    }
    Ok(Road {
        name: node.attribute("name").unwrap_or("").to_owned(),
        location: ctx.where_(node, rid),
        id,
        length,
        predecessor,
        successor,
        geometries,
        elevation,
        lane_offset,
        lane_sections,
    })
}

fn parse_link(ctx: &Ctx, node: Node, road: &str) -> Result<RoadLink, TrackError> {
    let rid = Some(road);
    let kind = node.attribute("elementType").unwrap_or("road");
    if kind != "road" {
        return Err(ctx.err(
            node,
            rid,
            format!("links to a \"{kind}\"; only road-to-road links are supported"),
        ));
    }
    let target = node
        .attribute("elementId")
        .ok_or_else(|| ctx.err(node, rid, "attribute \"elementId\" is missing"))?;
    let contact = match node.attribute("contactPoint") {
        Some("start") => ContactPoint::Start,
        Some("end") => ContactPoint::End,
        Some(other) => {
            return Err(ctx.err(
                node,
                rid,
                format!("contactPoint must be \"start\" or \"end\", got \"{other}\""),
            ));
        }
        None => return Err(ctx.err(node, rid, "attribute \"contactPoint\" is missing")),
    };
    Ok(RoadLink {
        road_id: target.to_owned(),
        contact,
        location: ctx.where_(node, rid),
    })
}

fn parse_geometry(ctx: &Ctx, node: Node, road: &str) -> Result<PlanGeometry, TrackError> {
    let rid = Some(road);
    let length = ctx.number(node, rid, "length")?;
    if length < 0.0 {
        return Err(ctx.err(
            node,
            rid,
            format!("length must not be negative, got {length}"),
        ));
    }
    let shape_node = node
        .children()
        .find(|c| c.is_element() && c.tag_name().name() != "userData")
        .ok_or_else(|| ctx.err(node, rid, "has no shape (line, arc, spiral or paramPoly3)"))?;
    let sid = rid;
    let shape = match shape_node.tag_name().name() {
        "line" => Shape::Line,
        "arc" => Shape::Arc {
            curvature: ctx.number(shape_node, sid, "curvature")?,
        },
        "spiral" => Shape::Spiral {
            curv_start: ctx.number(shape_node, sid, "curvStart")?,
            curv_end: ctx.number(shape_node, sid, "curvEnd")?,
        },
        "paramPoly3" => {
            let mut u = [0.0; 4];
            let mut v = [0.0; 4];
            for (i, c) in ["a", "b", "c", "d"].iter().enumerate() {
                u[i] = ctx.number(shape_node, sid, &format!("{c}U"))?;
                v[i] = ctx.number(shape_node, sid, &format!("{c}V"))?;
            }
            let normalized = match shape_node.attribute("pRange") {
                None | Some("normalized") => true,
                Some("arcLength") => false,
                Some(other) => {
                    return Err(ctx.err(
                        shape_node,
                        sid,
                        format!("pRange must be \"normalized\" or \"arcLength\", got \"{other}\""),
                    ));
                }
            };
            Shape::ParamPoly3 { u, v, normalized }
        }
        other => {
            return Err(ctx.err(
                shape_node,
                sid,
                format!("unknown geometry \"{other}\" (supported: line, arc, spiral, paramPoly3)"),
            ));
        }
    };
    Ok(PlanGeometry {
        s0: ctx.number(node, rid, "s")?,
        x: ctx.number(node, rid, "x")?,
        y: ctx.number(node, rid, "y")?,
        hdg: ctx.number(node, rid, "hdg")?,
        length,
        shape,
    })
}

fn parse_lane_section(
    ctx: &Ctx,
    node: Node,
    road: &str,
    span: f64,
) -> Result<LaneSection, TrackError> {
    let rid = Some(road);
    let s0 = ctx.number(node, rid, "s")?;
    let side = |tag: &str, sign: i32| -> Result<Vec<Lane>, TrackError> {
        let Some(side) = child(node, tag) else {
            return Ok(Vec::new());
        };
        let mut lanes = Vec::new();
        for lane in children(side, "lane") {
            let id: i32 = lane
                .attribute("id")
                .and_then(|t| t.trim().parse().ok())
                .ok_or_else(|| {
                    ctx.err(lane, rid, "attribute \"id\" is missing or not an integer")
                })?;
            if id.signum() != sign {
                return Err(ctx.err(
                    lane,
                    rid,
                    format!("lane id {id} does not belong in <{tag}>"),
                ));
            }
            let width = ctx.series(Some(lane), "width", road, "sOffset", (span, &LANE_WIDTH))?;
            if width.0.is_empty() {
                return Err(ctx.err(lane, rid, format!("lane {id} has no <width>")));
            }
            lanes.push(Lane {
                id,
                kind: lane.attribute("type").unwrap_or("none").to_owned(),
                width,
            });
        }
        lanes.sort_by_key(|l| l.id.abs());
        for (i, lane) in lanes.iter().enumerate() {
            if lane.id.unsigned_abs() as usize != i + 1 {
                return Err(ctx.err(
                    side,
                    rid,
                    format!(
                        "lane ids must be consecutive from {sign}, found {}",
                        lane.id
                    ),
                ));
            }
        }
        Ok(lanes)
    };
    Ok(LaneSection {
        s0,
        left: side("left", 1)?,
        right: side("right", -1)?,
        location: ctx.where_(node, rid),
    })
}
