"""Sections across a flow (paper figs. 4, 7, 8e): its channels, tubes and branching streams.

The flow's path comes from its footprint (flow_path.py). N sections lie at even spacing down it,
at the middles of N equal stretches, each a vertical slab (slice_plane.slab_thickness thick by
default) whose plane is normal to the path there. A section holds the slab's lava beside its own
stretch of the path (the path's nearest point within half a spacing, or a slab's thickness, of
the section): a plane meets the lava wherever it lies, and a flow that bends back would be cut
again on its other reach. Each section is cut into its streams (streams.py). Stiff lava is read
with the carapace rule of the slices (slicing.carapace_rule) over all the sections together, so
one threshold holds down the whole flow: half way from the core's value of the field (crystal
fraction, log10 viscosity or age) to the surface's, or a fixed threshold.

``across`` returns an xarray Dataset as ``slicing.analyse`` does: per section and stream its
class (channel, open, tube, enclosed, stiff), width, thickness, levées (left and right looking
down the path: width, height above the channel floor, mean field), core (area, width, mean
speed down the path, mean field) and roof; the sections' particles for the plots; the path.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from ..errors import UsageError
from ..viz.figures import pyplot, save
from .flow_path import FlowPath, flow_path
from .section_grid import section_grid
from .slice_plane import SlicePlane, slab_mask, slab_thickness
from .slicing import carapace_rule, colormap, default_field, describe_rule, field_values
from .streams import SIDES, Stream, find_streams
from .tubes import MIN_TUBE_CELLS

SUMMARY_SECTIONS = 10  # sections across each snapshot of a sweep's runs (fewer on short paths)
SUMMARY_UNITS = {"stream_count": "1", "channel_fraction": "1", "tube_fraction": "1",
                 "levee_height": "m", "tube_roof_thickness": "m"}
SUMMARY = tuple(SUMMARY_UNITS)
PER_STREAM = {  # Stream attribute: (units, long name)
    "u": ("m", "centre of the stream along the section (u: left looking down the path)"),
    "width": ("m", "stream width"),
    "thickness": ("m", "stream thickness, its tallest column"),
    "core_area": ("m2", "area of the flowing core"),
    "core_width": ("m", "width of the flowing core"),
    "core_speed": ("m s-1", "mean speed of the core's particles down the path"),
    "core_value": ("", "mean field of the core's particles"),
    "roof_thickness": ("m", "lava over a roofed core's crown"),
}
PER_SIDE = {
    "levee_width": ("m", "levee width"),
    "levee_height": ("m", "levee crest above the channel floor"),
    "levee_value": ("", "mean field of the levee's stiff particles"),
    "levee_speed": ("m s-1", "mean speed of the levee's stiff particles down the path"),
}


def across(ds: xr.Dataset, sections: int, particle_diameter: float, field: str | None = None,
           threshold: float | None = None, min_contrast: float | None = None,
           vent: dict | None = None, thickness: float | None = None,
           path: FlowPath | None = None) -> xr.Dataset:
    """``sections`` sections across the flow of snapshot ``ds`` down its ``path`` (default:
    flow_path.flow_path from ``vent``, {"x": .., "y": ..}), slabs ``thickness`` m thick
    (default slice_plane.slab_thickness), stiff lava by ``field`` (default:
    slicing.default_field) with ``threshold`` or ``min_contrast`` as in ``slicing.analyse``."""
    if not particle_diameter > 0:
        raise UsageError(f"particle_diameter = {particle_diameter} m: use a length > 0")
    if int(sections) != sections or sections < 1:
        raise UsageError(f"sections = {sections}: use a whole number >= 1")
    thickness = slab_thickness(particle_diameter) if thickness is None else thickness
    if not thickness > 0:
        raise UsageError(f"slab thickness = {thickness} m: use a length > 0")
    field = field or default_field(ds)
    values = field_values(ds, field)
    positions, velocity = ds["position"].values, ds["velocity"].values
    path = path or flow_path(positions, particle_diameter, vent)
    span = path.end - path.start
    if sections > span // thickness:
        raise UsageError(f"sections = {sections}: use 1 to {int(span // thickness)} (sections "
                         f"no closer than their {thickness:g} m slabs along this {span:.3g} m "
                         "path)")
    spacing = span / sections
    s = path.start + spacing * (np.arange(sections) + 0.5)
    points, tangents = path.at(s)
    along = path.nearest_arc_length(positions[:, :2], min(particle_diameter, 0.25 * spacing))
    reach = max(0.5 * spacing, thickness)
    cuts = []
    for k in range(sections):
        plane = SlicePlane((*points[k], 0.0), (*tangents[k], 0.0), thickness)
        keep = np.flatnonzero(slab_mask(positions, plane) & (np.abs(along - s[k]) <= reach))
        section = plane.coordinates(positions[keep])
        grid = section_grid(section[:, 0], section[:, 1], values[keep], particle_diameter) \
            if len(keep) else None
        cuts.append((keep, section, grid, velocity[keep, :2] @ tangents[k]))
    rule = _rule(cuts, values, field, threshold, min_contrast)
    streams = [find_streams(grid, rule, values[keep], speed) if grid is not None else []
               for keep, _, grid, speed in cuts]
    result = _dataset(streams, s, points, tangents, field)
    result = result.merge(_particles(cuts, values, rule)).merge(_path_dataset(path))
    result.attrs.update(
        time=float(ds["time"]), field=field, carapace_rule=rule.rule, threshold=rule.threshold,
        core_value=rule.core_value, surface_value=rule.surface_value,
        noise_floor=rule.noise_floor, particle_diameter=particle_diameter,
        slab_thickness=thickness, spacing=spacing, path_length=span, mean_width=path.width,
        source=list(path.source), source_is_vent=int(bool(vent)))
    return result


def _rule(cuts, values, field, threshold, min_contrast):
    """One carapace rule for all the sections' lava (slicing.carapace_rule)."""
    grids = [(keep, grid) for keep, _, grid, _ in cuts if grid is not None]
    if not grids:
        raise UsageError("no section across the flow's path holds lava")
    held = np.concatenate([values[keep] for keep, _ in grids])
    surface = np.concatenate([values[keep][grid.at_particles(grid.surface())]
                              for keep, grid in grids])
    cells = sum(int(grid.lava.sum()) for _, grid in grids)
    return carapace_rule(held, surface, min(0.5, MIN_TUBE_CELLS / cells), field, threshold,
                         min_contrast)


def _dataset(streams: list[list[Stream]], s, points, tangents, field) -> xr.Dataset:
    """Per section and stream (padded with NaN and class '') the streams' measures."""
    shape = (len(streams), max(1, max(len(found) for found in streams)))
    kinds = np.full(shape, "", dtype=object)
    per_stream = {name: np.full(shape, np.nan) for name in PER_STREAM}
    per_side = {name: np.full(shape + (2,), np.nan) for name in PER_SIDE}
    on_ground = np.zeros(shape, np.int8)
    for k, found in enumerate(streams):
        for j, stream in enumerate(found):
            kinds[k, j] = stream.kind
            on_ground[k, j] = stream.core_on_ground
            for name in per_stream:
                per_stream[name][k, j] = getattr(stream, name)
            for name in per_side:
                per_side[name][k, j] = getattr(stream, name)
    variables = {_variable(name): (("section", "stream"), data, {
        "units": PER_STREAM[name][0] or _units(field), "long_name": PER_STREAM[name][1]})
        for name, data in per_stream.items()}
    variables.update({name: (("section", "stream", "side"), data, {
        "units": PER_SIDE[name][0] or _units(field), "long_name": PER_SIDE[name][1]})
        for name, data in per_side.items()})
    variables["stream_class"] = (("section", "stream"), kinds, {
        "long_name": "channel, open, tube, enclosed or stiff ('': no stream)"})
    variables["core_on_ground"] = (("section", "stream"), on_ground, {
        "long_name": "1 where the core rests on the ground, 0 on stiff lava or none"})
    variables["stream_count"] = ("section", np.array([len(found) for found in streams]))
    return xr.Dataset(variables, coords={
        "s": ("section", s, {"units": "m", "long_name": "distance down the path from its "
                             "source"}),
        "section_x": ("section", points[:, 0], {"units": "m"}),
        "section_y": ("section", points[:, 1], {"units": "m"}),
        "normal_x": ("section", tangents[:, 0], {"long_name": "section normal, down the path"}),
        "normal_y": ("section", tangents[:, 1]),
        "side": ("side", list(SIDES), {"long_name": "looking down the path"})})


def _variable(name: str) -> str:
    """The dataset's name of a Stream attribute: the stream's own ones are prefixed."""
    return f"stream_{name}" if name in ("u", "width", "thickness") else name


def _units(field: str) -> str:
    return {"crystal_fraction": "1", "viscosity": "log10 Pa s", "age": "s"}[field]


def _particles(cuts, values, rule) -> xr.Dataset:
    """The sections' particles in (u, z), with their field and whether they are stiff."""
    number = np.concatenate([np.full(len(keep), k) for k, (keep, *_) in enumerate(cuts)])
    section = np.concatenate([cut[1] for cut in cuts])
    held = np.concatenate([values[keep] for keep, *_ in cuts])
    return xr.Dataset({
        "particle_section": ("section_particle", number),
        "section_u": ("section_particle", section[:, 0], {"units": "m"}),
        "section_z": ("section_particle", section[:, 1], {"units": "m"}),
        "section_value": ("section_particle", held),
        "is_stiff": ("section_particle", rule.is_carapace(held).astype(np.int8))})


def _path_dataset(path: FlowPath) -> xr.Dataset:
    return xr.Dataset({
        "path_x": ("path_point", path.points[:, 0], {"units": "m"}),
        "path_y": ("path_point", path.points[:, 1], {"units": "m"}),
        "path_s": ("path_point", path.arc_length, {"units": "m"}),
        "footprint_x": ("footprint_cell", path.footprint[:, 0], {"units": "m"}),
        "footprint_y": ("footprint_cell", path.footprint[:, 1], {"units": "m"})})


def across_summary(result: xr.Dataset) -> dict[str, float]:
    """What a table of runs needs from ``across``: the most streams a section holds, the
    shares of the sections that hold a channel and a tube, the mean levée height of the
    channels (both levées) and the mean roof thickness of the tubes (m; NaN where there is
    none)."""
    kinds = result.stream_class.values
    channels, tubes = kinds == "channel", kinds == "tube"
    heights = result.levee_height.values[channels]
    return {"stream_count": float(result.stream_count.max()),
            "channel_fraction": float(channels.any(axis=1).mean()),
            "tube_fraction": float(tubes.any(axis=1).mean()),
            "levee_height": float(np.nanmean(heights)) if channels.any() else np.nan,
            "tube_roof_thickness": float(result.roof_thickness.values[tubes].mean())
            if tubes.any() else np.nan}


def across_at_most(ds: xr.Dataset, sections: int, particle_diameter: float,
                   field: str | None = None, vent: dict | None = None) -> xr.Dataset:
    """``across`` with up to ``sections`` sections: fewer on a short path, no closer than
    their slabs' thickness (a UsageError where not even one fits)."""
    path = flow_path(ds["position"].values, particle_diameter, vent)
    fit = int((path.end - path.start) // slab_thickness(particle_diameter))
    return across(ds, max(min(sections, fit), 1), particle_diameter, field, vent=vent,
                  path=path)


def measure_across(ds: xr.Dataset, particle_diameter: float,
                   vent: dict | None = None) -> dict[str, float]:
    """``across_summary`` of ``SUMMARY_SECTIONS`` sections of one snapshot (fewer on a short
    path)."""
    return across_summary(across_at_most(ds, SUMMARY_SECTIONS, particle_diameter, vent=vent))


def across_table(result: xr.Dataset):
    """One row per section and stream (a pandas DataFrame): the numbers ``describe_across``
    prints."""
    sides = {f"{side[0].upper()}{short}": result[name].sel(side=side, drop=True)
             for side in SIDES for name, short in (("levee_width", "w"), ("levee_height", "h"),
                                                   ("levee_value", "_value"),
                                                   ("levee_speed", "_speed"))}
    columns = {"class": result.stream_class, "u": result.stream_u, "width": result.stream_width,
               "thick": result.stream_thickness, **sides, "core_value": result.core_value,
               "core_area": result.core_area, "core_w": result.core_width,
               "speed": result.core_speed, "roof": result.roof_thickness}
    table = xr.Dataset(columns).reset_coords(drop=True).to_dataframe()
    table = table[table["class"] != ""].reset_index()
    table.insert(1, "s", result.s.values[table["section"]])
    table["section"] += 1
    table["stream"] += 1
    return table


def describe_across(result: xr.Dataset) -> list[str]:
    """The sections in plain lines: the path, the stiff lava's rule, a table of the streams."""
    attrs = result.attrs
    source = "the vent" if attrs["source_is_vent"] else "its higher end"
    lines = [f"path: {attrs['path_length']:.3g} m of the flow's path from {source} at "
             f"({attrs['source'][0]:.4g}, {attrs['source'][1]:.4g}) m, mean width "
             f"{attrs['mean_width']:.3g} m; {result.sizes['section']} sections "
             f"{attrs['spacing']:.3g} m apart, slabs {attrs['slab_thickness']:g} m thick",
             describe_rule(attrs, "stiff lava")]
    if not (result.stream_class.values != "").any():
        return lines + ["no stream: no section holds lava"]
    units = _units(attrs["field"])
    lines.append(f"s, u, width, thick(ness), levees left/right (L, R: w width, h height above "
                 f"the channel floor), core_w, roof in m; core_area m2; speed down the path "
                 f"m/s; values {attrs['field']} ({units})")
    text = across_table(result).to_string(index=False, na_rep="-",
                                          float_format=lambda v: f"{v:.3g}")
    return lines + text.splitlines()


def plot_across(result: xr.Dataset, path) -> None:
    """A strip of the sections, one panel each at one scale, coloured by the field with the
    stiff lava outlined (red) and each stream's class above it, beside a plan of the
    footprint, the path and the sections."""
    plt = pyplot()
    from matplotlib.colors import Normalize
    from matplotlib.tri import Triangulation

    count, d = result.sizes["section"], result.attrs["particle_diameter"]
    u, z = result.section_u.values, result.section_z.values
    value, number = result.section_value.values, result.particle_section.values
    stiff = result.is_stiff.values.astype(float)
    lowest, highest = (np.nanmin(value), np.nanmax(value)) if len(value) else (0.0, 1.0)
    pad = 0.0 if highest > lowest else 0.05 * abs(lowest) or 1.0  # uniform lava: mid-scale
    norm = Normalize(lowest - pad, highest + pad)  # one colour scale for all the sections
    lows = [z[number == k].min() if (number == k).any() else 0.0 for k in range(count)]
    span = (u.min() - d, u.max() + d) if len(u) else (-1.0, 1.0)
    rise = max([z[number == k].max() - lows[k] for k in range(count) if (number == k).any()]
               or [1.0]) + 2 * d
    ratios = (1.0, 2.6, 0.05)  # plan, sections, colour bar
    inches = 0.8 * 13 * ratios[1] / sum(ratios)  # a section panel's width, less its margins
    scale = inches / (span[1] - span[0])  # inches a metre, in every section
    fig = plt.figure(figsize=(13, 1.2 + (np.clip(scale * rise, 0.4, 3.0) + 0.5) * count))
    layout = fig.add_gridspec(count, 3, width_ratios=ratios)
    plan = fig.add_subplot(layout[:, 0])
    plan.scatter(result.footprint_x, result.footprint_y, s=2, c="0.8", marker="s", lw=0)
    plan.plot(result.path_x, result.path_y, "C0-", lw=1)
    axes = []
    for k in range(count):
        across_axis = np.array([-float(result.normal_y[k]), float(result.normal_x[k])])
        ends = np.array([result.section_x[k], result.section_y[k]]) + np.outer(span, across_axis)
        plan.plot(ends[:, 0], ends[:, 1], "C3-", lw=1)
        plan.annotate(str(k + 1), ends[1], fontsize=8, color="C3")
        ax = fig.add_subplot(layout[k, 1])
        ax.set_facecolor("0.85")
        mine = number == k
        points = ax.scatter(u[mine], z[mine], c=value[mine], s=(72 * scale * d)**2,  # pt^2
                            norm=norm, cmap=colormap(result.attrs["field"]), lw=0)
        if mine.sum() > 3 and 0 < stiff[mine].sum() < mine.sum():
            mesh = Triangulation(u[mine], z[mine])
            corners = np.stack([mesh.x[mesh.triangles], mesh.y[mesh.triangles]], axis=-1)
            sides = np.linalg.norm(corners - np.roll(corners, 1, axis=1), axis=-1)
            mesh.set_mask(sides.max(axis=1) > 2 * d)  # no triangles across the air
            ax.tricontour(mesh, stiff[mine], levels=[0.5], colors="C3", linewidths=1)
        for j in np.flatnonzero(result.stream_class.values[k] != ""):
            ax.text(float(result.stream_u[k, j]), 1.0,
                    f"{j + 1}: {result.stream_class.values[k, j]}", fontsize=8,
                    transform=ax.get_xaxis_transform(), ha="center", va="bottom")
        ax.set_xlim(*span)
        ax.set_ylim(lows[k] - d, lows[k] - d + rise)
        ax.set_aspect("equal", adjustable="box")
        ax.set_ylabel(f"{k + 1}: s = {float(result.s[k]):.3g} m\nz (m)", fontsize=8)
        axes.append(ax)
    axes[-1].set_xlabel("u, across the path (m; left looking down it)")
    plan.set_aspect("equal")
    plan.set_xlabel("x (m)")
    plan.set_ylabel("y (m)")
    plan.set_title("footprint, path (blue), sections (red)", fontsize=9)
    fig.colorbar(points, cax=fig.add_subplot(layout[:, 2]),
                 label=f"{result.attrs['field']} ({_units(result.attrs['field'])})")
    fig.suptitle(f"sections across the flow at t = {result.attrs['time']:.4g} s; red: stiff "
                 "lava / core")
    save(fig, path)
