#!/usr/bin/env python3
"""Generate Z-COACH's own default circuit, `core/tracks/zpark.xodr`.

The circuit is authored here (not derived from any real track): a 700 m main straight, a
hairpin, two fast sweepers, a chicane and two medium corners, closed exactly by solving for the
lengths of three straights. It is written as three OpenDRIVE roads, the middle one stored in
reverse (lanes on its left, linked by contact point "end"), so that the loader's road chaining
and reversal are exercised by the shipped track itself.

Run from the repository root: python3 scripts/make_default_track.py
The output is deterministic (same bytes every run); a test checks the shipped file loads as a
closed loop.
"""
import math

STEP = 0.001  # integration step for closure (m)
L2 = 150.0  # the straight after the left sweeper (m)


def line(length):
    return ("line", length, 0.0, 0.0)


def arc(length, k):
    return ("arc", length, k, k)


def spiral(length, k0, k1):
    return ("spiral", length, k0, k1)


def corner(radius, angle, entry, exit_=None, right=False):
    """Spiral-in, arc, spiral-out turning `angle` radians in total."""
    exit_ = entry if exit_ is None else exit_
    k = (-1.0 if right else 1.0) / radius
    turned = abs(k) * (entry + exit_) / 2.0
    arc_len = (angle - turned) * radius
    assert arc_len > 0, (radius, angle, entry)
    return [spiral(entry, 0.0, k), arc(arc_len, k), spiral(exit_, k, 0.0)]


def advance(pose, seg, n=None):
    """Integrate a constant-or-linear-curvature segment (midpoint rule on fine steps)."""
    x, y, h = pose
    kind, length, k0, k1 = seg
    if length == 0.0:
        return pose
    if kind == "line":
        return (x + length * math.cos(h), y + length * math.sin(h), h)
    n = n or max(1, int(length / STEP))
    ds = length / n
    for i in range(n):
        sm = (i + 0.5) * ds
        hm = pose[2] + k0 * sm + (k1 - k0) * sm * sm / (2 * length)
        x += ds * math.cos(hm)
        y += ds * math.sin(hm)
    h = pose[2] + k0 * length + (k1 - k0) * length / 2
    return (x, y, h)


def layout(l1, l2, l3):
    road_a = [line(700.0)] + corner(20.0, math.pi, 40.0) + [line(250.0)]
    road_b = (
        corner(300.0, 0.6, 30.0, right=True)
        + [line(l1)]
        + corner(220.0, 0.936, 30.0)
        + [line(l2)]
    )
    chicane = corner(45.0, 0.778, 15.0) + corner(45.0, 1.556, 15.0, right=True) + corner(45.0, 0.778, 15.0)
    turned = math.pi - 0.6 + 0.936
    medium = 1.3
    final = 2 * math.pi - turned - medium
    road_c = chicane + [line(200.0)] + corner(70.0, medium, 25.0) + [line(60.0)] + corner(90.0, final, 30.0) + [line(l3)]
    return road_a, road_b, road_c


def walk(roads):
    pose = (0.0, 0.0, 0.0)
    starts = []
    for road in roads:
        starts.append([])
        for seg in road:
            starts[-1].append(pose)
            pose = advance(pose, seg)
    return starts, pose


def solve():
    """Find l1 and l3 such that the loop closes (l2 fixed); the end point is affine in them."""
    l2 = L2
    base = walk(layout(0.0, l2, 0.0))[1]
    e1 = walk(layout(1.0, l2, 0.0))[1]
    e3 = walk(layout(0.0, l2, 1.0))[1]
    a = [[e1[0] - base[0], e3[0] - base[0]], [e1[1] - base[1], e3[1] - base[1]]]
    b = [-base[0], -base[1]]
    det = a[0][0] * a[1][1] - a[0][1] * a[1][0]
    l1 = (b[0] * a[1][1] - a[0][1] * b[1]) / det
    l3 = (a[0][0] * b[1] - b[0] * a[1][0]) / det
    assert l1 > 20 and l3 > 20, (l1, l3)
    return l1, l2, l3


def reverse_road(segs, start_pose):
    """The same road described from its far end back to its start (curvatures negated)."""
    starts = []
    pose = start_pose
    for seg in segs:
        starts.append(pose)
        pose = advance(pose, seg)
    end = pose
    rev = []
    for kind, length, k0, k1 in reversed(segs):
        rev.append((kind, length, -k1, -k0))
    x, y, h = end
    return rev, (x, y, h + math.pi)


def fmt(v):
    return f"{v:.16e}"


def geometry_xml(segs, pose):
    out, s = [], 0.0
    for seg in segs:
        kind, length, k0, k1 = seg
        x, y, h = pose
        h = math.atan2(math.sin(h), math.cos(h))
        out.append(f'            <geometry s="{fmt(s)}" x="{fmt(x)}" y="{fmt(y)}" hdg="{fmt(h)}" length="{fmt(length)}">')
        if kind == "line":
            out.append("                <line/>")
        elif kind == "arc":
            out.append(f'                <arc curvature="{fmt(k0)}"/>')
        else:
            out.append(f'                <spiral curvStart="{fmt(k0)}" curvEnd="{fmt(k1)}"/>')
        out.append("            </geometry>")
        pose = advance(pose, seg)
        s += length
    return out, s


def lanes_xml(reversed_road):
    w = lambda lane_id, kind, width: (
        f'                    <lane id="{lane_id}" type="{kind}" level="false">\n'
        f'                        <width sOffset="0" a="{fmt(width)}" b="0" c="0" d="0"/>\n'
        f"                    </lane>"
    )
    offset = -5.0 if reversed_road else 5.0
    if reversed_road:
        left = [w(1, "driving", 10.0), w(2, "shoulder", 1.0)]
        right = [w(-1, "shoulder", 1.0)]
    else:
        left = [w(1, "shoulder", 1.0)]
        right = [w(-1, "driving", 10.0), w(-2, "shoulder", 1.0)]
    return [
        "        <lanes>",
        f'            <laneOffset s="0" a="{fmt(offset)}" b="0" c="0" d="0"/>',
        '            <laneSection s="0">',
        "                <left>", *left, "                </left>",
        '                <center>\n                    <lane id="0" type="none" level="false"/>\n                </center>',
        "                <right>", *right, "                </right>",
        "            </laneSection>",
        "        </lanes>",
    ]


def smoothstep(z0, z1, length):
    h = z1 - z0
    return f'            <elevation s="0" a="{fmt(z0)}" b="0" c="{fmt(3 * h / length**2)}" d="{fmt(-2 * h / length**3)}"/>'


def main():
    l1, l2, l3 = solve()
    road_a, road_b, road_c = layout(l1, l2, l3)
    starts, end = walk([road_a, road_b, road_c])
    assert math.hypot(end[0], end[1]) < 1e-6 and abs(end[2] - 2 * math.pi) < 1e-9, end
    rev_b, rev_b_start = reverse_road(road_b, starts[1][0])
    roads = [
        ("0", "Main straight and hairpin", road_a, starts[0][0], False,
         ("road", "2", "end"), ("road", "1", "end"), (0.0, -6.0)),
        ("1", "Sweepers (stored reversed)", rev_b, rev_b_start, True,
         ("road", "2", "start"), ("road", "0", "end"), (-6.0, -6.0)),
        ("2", "Chicane and final corners", road_c, starts[2][0], False,
         ("road", "1", "start"), ("road", "0", "start"), (-6.0, 0.0)),
    ]
    lines = ['<?xml version="1.0" encoding="UTF-8"?>', "<OpenDRIVE>",
             '    <header revMajor="1" revMinor="4" name="Z-Park" version="1" vendor="Z-COACH"/>']
    total = 0.0
    for rid, name, segs, pose, rev, pred, succ, (z0, z1) in roads:
        geo, length = geometry_xml(segs, pose)
        total += length
        lines.append(f'    <road name="{name}" length="{fmt(length)}" id="{rid}" junction="-1">')
        lines.append("        <link>")
        lines.append(f'            <predecessor elementType="{pred[0]}" elementId="{pred[1]}" contactPoint="{pred[2]}"/>')
        lines.append(f'            <successor elementType="{succ[0]}" elementId="{succ[1]}" contactPoint="{succ[2]}"/>')
        lines.append("        </link>")
        lines.append("        <planView>")
        lines.extend(geo)
        lines.append("        </planView>")
        lines.append("        <elevationProfile>")
        lines.append(smoothstep(z0, z1, length))
        lines.append("        </elevationProfile>")
        lines.extend(lanes_xml(rev))
        lines.append("    </road>")
    lines.append("</OpenDRIVE>")
    with open("core/tracks/zpark.xodr", "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"wrote core/tracks/zpark.xodr: 3 roads, {total:.1f} m (l1={l1:.1f} l2={l2:.1f} l3={l3:.1f})")


if __name__ == "__main__":
    main()
