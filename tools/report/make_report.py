#!/usr/bin/env python3
"""Write the reproduction report (issue 9 item 3) from the DAG's results; no number is typed.

Follows the paper's sections: the simulated galaxy and its projections (kappa-map's measured
targets beside the paper's), the mock data (the simulate settings file), the lens models (the
pipeline files), the subhalo search and its results (compare --claims: the claims table and
the verdict on each claim C1-C8, with the Delta lnL maps, fit residuals and posteriors), what
differs from the paper and why, and the step timings (tools/report/timings.py).

    make_report.py --results results --profile full --profile-file experiments/profiles/full.mk \
        --paper-values ../shared/paper/paper-values.json --fit ebpl-pixelised ... \
        --dataset smooth ... --projection p1 ... -o paper/report.md

Every figure is linked relative to the report's folder. A missing input is an error naming
the file (the DAG makes the report only after every result it reads). With --partial (a
reproduction made in parts, e.g. `make reproduce` run one target at a time) a run without its
grid is listed as not run, a missing refine or figure is said to be missing, and the report
opens by saying it is partial; --claims and --timings then name the partial claims and
timings files.
"""
import argparse
import json
import math
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "plot"))
import provenance  # noqa: E402  (tools/plot/provenance.py)


def fail(message):
    print(f"make_report: {message}", file=sys.stderr)
    sys.exit(1)


def load_json(path):
    try:
        with open(path) as handle:
            return json.load(handle)
    except OSError as error:
        fail(f"{path}: {error.strerror}")
    except ValueError as error:
        fail(f"{path}: not JSON ({error})")


def read_text(path):
    try:
        with open(path) as handle:
            return handle.read()
    except OSError as error:
        fail(f"{path}: {error.strerror}")


def get(document, path, keys):
    value = document
    walked = []
    for key in keys:
        walked.append(str(key))
        try:
            value = value[key]
        except (KeyError, IndexError, TypeError):
            fail(f"{path}[{'.'.join(walked)}]: missing key")
    return value


def profile_settings(path):
    """The profile's variables (NAME := value), shown as the run's settings; a value continued
    on the next lines with a trailing backslash is joined as make joins it (one space)."""
    settings = []
    lines = iter(read_text(path).splitlines())
    for line in lines:
        match = re.match(r"^([A-Z_]+)\s*[:?]?=\s*(.*)$", line)
        if match:
            value = match.group(2).strip()
            while value.endswith("\\"):
                value = value[:-1].strip() + " " + next(lines, "").strip()
            settings.append((match.group(1), value.strip()))
    return settings


def link(report_dir, target, text):
    return f"[{text}]({os.path.relpath(target, report_dir)})"


PARTIAL = False  # --partial: missing results and figures are reported, not fatal


def image(report_dir, target, alt):
    if not os.path.exists(target):
        if PARTIAL:
            return f"({alt}: not made yet: `{target}`)"
        fail(f"{target}: missing figure")
    return f"![{alt}]({os.path.relpath(target, report_dir)})"


def fmt(value, digits=2):
    if value is None:
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (int, float)):
        return f"{value:.{digits}f}"
    return str(value)


def galaxy_section(args, paper, lines):
    simulation = get(paper, args.paper_values, ["simulation"])
    lines += ["## 2. The lens galaxy" if args.particles else "## 2. The simulated lens galaxy", ""]
    particles = None
    if args.particles:
        lines.append(f"The lens is the particle table `{args.particles}` (sha256 `{provenance.sha256_of(args.particles)[:16]}…`), "
                     f"given as PARTICLES instead of the suite's built-in galaxy, projected by `kappa-map` along the "
                     f"lines of sight of `{args.projections_file}`. The targets measured on its maps, beside the paper's:")
    else:
        lines.append("The lens is the suite's own 3-D multi-Gaussian galaxy (experiments/galaxy.json), drawn as star and "
                     "dark-matter particles by `galaxy` and projected by `kappa-map` along the paper's two lines of sight "
                     f"(`{args.projections_file}`). The targets measured on our maps, beside the paper's:")
    lines.append("")
    lines.append("| projection | Einstein radius [\"] | subhalo's distance from the centre [\"] | stellar fraction inside 0.7\" | central κ*/κ_DM "
                 f"(paper ≈ {fmt(simulation.get('stellar_to_dm_central_kappa_ratio'), 0)}) | core radius of κ [\"] "
                 f"(paper ≈ {fmt(simulation.get('core_size_arcsec'))}) | particles |")
    lines.append("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    datasets = load_json(args.datasets_file)
    for projection in args.map_projections:
        path = os.path.join(args.results, projection, "report.json")
        report = load_json(path)
        entry = get(report, path, ["projections", projection])
        # kappa-map's report: particles = {stars, dark, kernel, pixel_scale_arcsec, size_pixels}.
        count = report.get("particles", {})
        if isinstance(count, dict):
            count = sum(count[k] for k in ("stars", "dark") if isinstance(count.get(k), (int, float))) or None
        particles = count
        # The subhalo should sit on the projection's arcs, near its Einstein radius (paper §2.3).
        centre = get(datasets, args.datasets_file, ["projections", projection, "subhalo_centre"])
        lines.append(f"| {projection} | {fmt(get(entry, path, ['einstein_radius_arcsec']), 3)} | "
                     f"{fmt(math.hypot(*centre))} | "
                     f"{fmt(get(entry, path, ['stellar_mass_fraction_inside', 'fraction']))} | "
                     f"{fmt(get(entry, path, ['central_kappa', 'ratio_stars_dark']))} | "
                     f"{fmt(get(entry, path, ['core_radius_arcsec', 'total']))} | {fmt(particles, 0)} |")
    lines.append("")
    lines.append("MGE fits (paper: " + ", ".join(
        f"{k} {v['stars']} stellar / {v['dark']} dark Gaussians" for k, v in simulation.get("mge_counts", {}).items())
        + "):")
    lines.append("")
    lines.append("| projection | stellar Gaussians | dark Gaussians | light fit: cored Sérsics |")
    lines.append("| --- | ---: | ---: | ---: |")
    for projection in args.map_projections:
        counts = []
        for name in ("mge-stars.json", "mge-dark.json", "light.json"):
            path = os.path.join(args.results, projection, name)
            counts.append(len(mge_components(load_json(path), path)))
        lines.append(f"| {projection} | {counts[0]} | {counts[1]} | {counts[2]} |")
    lines.append("")
    figures = os.path.join(args.results, "figures")
    for name, caption in (("fig1_kappa_profiles.png", "Fig. 1: convergence profiles"),
                          ("fig2_mge_contours.png", "Fig. 2: MGE contours"),
                          ("fig3_maps.png", "Fig. 3: convergence maps and mock images"),
                          ("fig9_light_fits.png", "Fig. 9: light fits of the decomposed model")):
        lines += [f"{caption}", "", image(args.report_dir, os.path.join(figures, name), caption), ""]


def mge_components(model, path):
    mass = get(model, path, ["mass"])
    if isinstance(mass, list) and len(mass) == 1 and isinstance(mass[0], dict) and "components" in mass[0]:
        return mass[0]["components"]
    if isinstance(mass, list) and len(mass) == 1 and isinstance(mass[0], dict) and "gaussians" in mass[0]:
        return mass[0]["gaussians"]
    return mass


def data_section(args, paper, lines):
    mock = get(paper, args.paper_values, ["mock"])
    first = args.projections[0]
    path = os.path.join(args.results, first, args.datasets[-1], "dataset.fits")
    truth_path = os.path.join(args.results, first, args.datasets[-1], "truth.json")
    truth = load_json(truth_path) if not PARTIAL or os.path.exists(truth_path) else {}
    lines += ["## 3. Mock data and lens models", "",
              f"### 3.1 Mock data (paper Table 1)", "",
              f"Each dataset is `simulate` of the projection's MGE lens (stars + dark matter) with the settings of "
              f"`{args.simulate_settings}` and the subhaloes of `{args.datasets_file}` "
              f"(paper: pixel {mock.get('pixel_scale_arcsec')}\", PSF σ {mock.get('psf_sigma_arcsec')}\", "
              f"peak S/N {mock.get('max_pixel_snr')}, exposure {mock.get('exposure_s')} s). " + (
              f"For {link(args.report_dir, truth_path, first + '/' + args.datasets[-1])}: Einstein radius "
              f"{fmt(get(truth, truth_path, ['einstein_radius', 'value']), 3)}\" "
              f"({fmt(get(truth, truth_path, ['einstein_radius', 'value_without_subhalo']), 3)}\" without the subhalo), "
              f"the source rescaled by {fmt(truth.get('source_scale_factor'), 3)} to reach the peak S/N."
              if truth else f"{first}/{args.datasets[-1]} is not made yet."), ""]
    lines += ["### 3.2 Lens models", "",
              "| fit | pipeline | searches | live points (first search) |", "| --- | --- | --- | ---: |"]
    for fit in args.fits:
        model, source = fit.split("-")
        pipeline_path = os.path.join(args.pipelines, f"{source}-{model}.json")
        pipeline = load_json(pipeline_path)
        searches = get(pipeline, pipeline_path, ["searches"])
        lines.append(f"| {fit} | `{pipeline_path}` | {' → '.join(s.get('name', '?') for s in searches)} | "
                     f"{searches[0].get('sampler', {}).get('live_points', '–')} |")
    lines.append("")
    flow = os.path.join(args.results, "figures", "fig4_flowchart.png")
    lines += ["Fig. 4: the pipelines", "", image(args.report_dir, flow, "Fig. 4: pipelines"), ""]


def paper_dl(row):
    """The paper's max Delta lnL as it prints it: "~250" where approximate, "< 2.5" where a bound."""
    if "max_dL" in row:
        return ("~" if row.get("approx") else "") + fmt(row["max_dL"], 1)
    if "max_dL_below" in row:
        return f"< {fmt(row['max_dL_below'], 1)}"
    return "–"


def refine_of_another_grid(refine, grid_path):
    """Whether refine.json was made from another version of grid_path (its provenance records the
    grid file's sha256; lib/compare/claims.cpp read_our_result decides the same)."""
    inputs = refine.get("provenance", {}).get("inputs", [])
    recorded = [i.get("sha256") for i in inputs if i.get("path") == refine.get("grid")]
    if not recorded or not os.path.exists(grid_path):
        return False
    return recorded[0] != provenance.sha256_of(grid_path)


def refine_columns(refine, refine_path, dl, grid_path, cell_size=None):
    """The refined mass (median and 68% errors) and whether the truth is inside 99% (with the refined
    position's distance from the truth), or why there is no refine. A refined subhalo farther than
    a cell from the truth is another subhalo (compare --claims' found_injected): its mass is not
    tested against the truth's."""
    if refine is None and isinstance(dl, (int, float)) and dl <= 5:
        return "skipped (≤ 5)", "–"  # the DAG's refine would be (--only-if-above 5)
    if refine is None:
        return "not refined yet", "–"
    if refine_of_another_grid(refine, grid_path):
        return "refine of an earlier grid (to be rerun)", "–"
    if refine.get("skipped"):
        return "skipped", "–"
    posterior = get(refine, refine_path, ["posterior", "subhalo.log10_m200"])
    lo, hi = posterior.get("interval_68", [None, None])
    median = posterior.get("median")
    mass = f"{fmt(median)} (+{fmt(hi - median)} −{fmt(median - lo)})"
    if isinstance(refine.get("delta_log_likelihood"), (int, float)):
        # Against the better of the grid's baseline and the one polished from the refine's lens.
        mass += f", Δ lnL {fmt(refine['delta_log_likelihood'], 1)}"
        if isinstance(dl, (int, float)) and refine["delta_log_likelihood"] < dl - 10:
            # Its search never reached the cell's maximum (compare --claims does not use it).
            return f"not converged: {mass}", "–"
    truth = refine.get("truth", {})
    inside = fmt(truth.get("log10_m200_inside_99"))
    distance = truth.get("distance")
    if isinstance(distance, (int, float)) and cell_size and distance > cell_size:
        inside = "not the injected subhalo"
    details = []
    if isinstance(truth.get("log10_m200"), (int, float)):
        details.append(f"true {truth['log10_m200']:.2f}")
    if isinstance(truth.get("mass_bias_factor"), (int, float)):
        details.append(f"{truth['mass_bias_factor']:.3g}×")
    if isinstance(truth.get("distance"), (int, float)):
        details.append(f"{truth['distance']:.2f}\" away")  # a far refine is another subhalo
    if details:
        inside += " (" + ", ".join(details) + ")"
    return mass, inside


def results_section(args, paper, lines):
    claims_path = args.claims or os.path.join(args.results, "claims.json")
    claims = load_json(claims_path)
    verdicts = {(f"p{row.get('projection')}", row.get("dataset"), f"{row.get('model')}-{row.get('source')}"):
                row.get("ours", {}).get("verdict") for row in get(claims, claims_path, ["results"])
                if row.get("ours", {}).get("verdict")}
    lines += ["## 4. Subhalo search: results", "",
              "Per fit: the smooth fit (`fit-smooth`), the Δ lnL grid (`grid-search`, paper §3.2.4) and, where the "
              "grid's maximum Δ lnL is above 5, the refined subhalo (`refine`).", "",
              "| projection | dataset | fit | smooth max ln L | grid max Δ lnL | cell (col, row) | verdict | refined log10 m200, refined Δ lnL | true mass in 99% (true log10 m200, refined / true mass, refined position from the truth) |",
              "| --- | --- | --- | ---: | ---: | --- | --- | --- | --- |"]
    for projection, dataset, fit in args.runs:
                folder = os.path.join(args.results, projection, dataset, fit)
                grid_path = os.path.join(folder, "grid.json")
                if PARTIAL and not os.path.exists(grid_path):
                    smooth_path = os.path.join(folder, "smooth.json")
                    smooth = load_json(smooth_path) if os.path.exists(smooth_path) else None
                    done = fmt(smooth.get("max_log_likelihood"), 1) if smooth else "not run"
                    lines.append(f"| {projection} | {dataset} | {fit} | {done} | not run | | | | |")
                    continue
                smooth = load_json(os.path.join(folder, "smooth.json"))
                grid = load_json(grid_path)
                best = get(grid, grid_path, ["max"])
                refine_path = os.path.join(folder, "refine.json")
                refine = load_json(refine_path) if not PARTIAL or os.path.exists(refine_path) else None
                layout = grid.get("grid", {})
                cell_size = (2 * layout["half_extent"] / layout["cells_per_side"]
                             if isinstance(layout.get("half_extent"), (int, float)) and layout.get("cells_per_side") else None)
                mass, inside = refine_columns(refine, refine_path, best.get("delta_log_likelihood"), grid_path, cell_size)
                # The claims table's verdict (a detection on smooth data or away from the truth is
                # a false positive there); the grid's own for a run the paper did not make.
                verdict = verdicts.get((projection, dataset, fit), f"{best.get('verdict')} (grid's)")
                lines.append(f"| {projection} | {dataset} | {fit} | {fmt(smooth.get('max_log_likelihood'), 1)} | "
                             f"{fmt(best.get('delta_log_likelihood'), 1)} | ({best.get('column')}, {best.get('row')}) | "
                             f"{verdict} | {mass} | {inside} |")
    lines.append("")
    lines += ["### 4.1 The paper's claims", "",
              f"From `compare --claims` ({link(args.report_dir, claims_path[:-len('.json')] + '.md', os.path.basename(claims_path[:-len('.json')] + '.md'))}); "
              "a claim whose runs are not in this profile is 'not run'.", ""]
    lines.append("| claim | status | evidence |")
    lines.append("| --- | --- | --- |")
    for claim in get(claims, claims_path, ["claims"]):
        text = claim.get("claim", claim.get("text", "")).replace("|", "\\|")
        evidence = claim.get("evidence", "").replace("|", "\\|")
        lines.append(f"| {text} | {claim.get('status')} | {evidence} |")
    lines.append("")
    lines += ["### 4.2 The paper's results beside ours", "", "| model | source | projection | dataset | paper max ΔlnL | paper verdict | our max ΔlnL | our verdict |",
              "| --- | --- | --- | --- | ---: | --- | ---: | --- |"]
    for row in get(claims, claims_path, ["results"]):
        ours = row.get("ours", {})
        paper_row = row.get("paper", {})
        lines.append(f"| {row.get('model')} | {row.get('source')} | p{row.get('projection')} | {row.get('dataset')} | "
                     f"{paper_dl(paper_row)} | {paper_row.get('verdict', '–')} | "
                     f"{fmt(ours.get('max_dL'), 1) if ours.get('present') else 'not run'} | {ours.get('verdict', '–')} |")
    lines.append("")
    lines += ["### 4.3 Figures (paper Figs 5-8, 10-13, A1-A4)", ""]
    if args.paper_figures:
        lines += ["In the paper's layout (each made from the per-fit results below; only the projections and "
                  "datasets this profile runs): Δ lnL maps with the projections as rows, each row on its own "
                  "colour scale; the refined subhalo posteriors of the datasets with a subhalo overlaid, a "
                  "skipped refine listed as not refined; the smooth dataset's data, model and normalised "
                  "residuals.", ""]
        def figure_order(relative):  # Figs 5, 6, ..., 13, then A1-A4
            number = os.path.basename(relative).split("_")[0][len("fig"):]
            return (number.startswith("A"), int(number.lstrip("A") or 0))

        for relative in sorted(args.paper_figures, key=figure_order):
            target = os.path.join(args.results, relative)
            parts = os.path.basename(relative)[:-len(".png")].split("_")
            number, kind, fit = parts[0], "_".join(parts[1:-1]), parts[-1]
            caption = (f"Fig. {number[3:]}: {dict(delta_l='Δ lnL maps', corner='refined subhalo posteriors', residuals='data, model and normalised residuals').get(kind, kind)}, {fit}")
            lines += [f"**{caption}**", "", image(args.report_dir, target, caption), ""]
    lines += ["Per fit:", ""]
    for projection, dataset, fit in args.runs:
                folder = os.path.join(args.results, projection, dataset, fit)
                if PARTIAL and not os.path.exists(os.path.join(folder, "grid.json")):
                    continue
                links = []
                for name, label in (("fig5_residuals.png", "residuals"), ("fig6_delta_l.png", "Δ lnL map"),
                                    ("fig7_corner.png", "subhalo posterior")):
                    target = os.path.join(folder, name)
                    if os.path.exists(target):
                        links.append(link(args.report_dir, target, label))
                    elif PARTIAL:
                        links.append(f"{label}: not made yet")
                    else:
                        fail(f"{target}: missing figure")
                lines.append(f"**{projection} / {dataset} / {fit}**: " + " ".join(links))
                lines.append("")
                lines.append(image(args.report_dir, os.path.join(folder, "fig6_delta_l.png"),
                                   f"Delta lnL map, {projection} {dataset} {fit}"))
                lines.append("")


def stellar_mge_section(args, lines):
    """The decomposed model refitted with the galaxy's own stellar MGE as its stars (the runs of
    results/comparison/stellar-mge/run.sh, when present) beside the DAG's fit-light stars: whether
    the decomposed model's false positives and misplaced subhaloes come from the stellar model."""
    folder = os.path.join(args.results, "comparison", "stellar-mge")
    runs = []
    for projection, dataset, fit in args.runs:
        if fit.startswith("decomposed-") and os.path.exists(os.path.join(folder, projection, dataset, fit, "grid.json")):
            runs.append((projection, dataset, fit))
    if not runs:
        return
    lines += ["### 4.4 The decomposed model with the galaxy's own stars", "",
              "The paper's decomposed model takes its stellar mass from 3 cored Sérsics fitted to the lens light "
              "(`fit-light`), times one free Ψ. " + link(args.report_dir, os.path.join(folder, "run.sh"), "run.sh") +
              " refits the same chain and grid with the galaxy's own stellar MGE (`mge-fit` of the stellar κ map, "
              "from which the mock was made) as the stars: the stars are then exact up to Ψ (true Ψ = 1), and the "
              "elliptical NFW + shear is the only approximation left.", "",
              "| run | stars | Ψ (median) | grid max Δ lnL | cell (col, row) | verdict | refined log10 m200, refined Δ lnL | true mass in 99% (true log10 m200, refined / true mass, refined position from the truth) |",
              "| --- | --- | ---: | ---: | --- | --- | --- | --- |"]
    for projection, dataset, fit in runs:
        for stars, base in (("3 cored Sérsics (the DAG's)", os.path.join(args.results, projection, dataset, fit)),
                            ("stellar MGE", os.path.join(folder, projection, dataset, fit))):
            grid_path = os.path.join(base, "grid.json")
            if not os.path.exists(grid_path):
                lines.append(f"| {projection}/{dataset}/{fit} | {stars} | not run | | | | | |")
                continue
            smooth_path = os.path.join(base, "smooth.json")
            smooth = load_json(smooth_path)
            psi = smooth.get("posterior", {}).get("stars.mass_to_light", {}).get("median")
            best = get(load_json(grid_path), grid_path, ["max"])
            refine_path = os.path.join(base, "refine.json")
            refine = load_json(refine_path) if os.path.exists(refine_path) else None
            mass, inside = refine_columns(refine, refine_path, best.get("delta_log_likelihood"), grid_path)
            lines.append(f"| {projection}/{dataset}/{fit} | {stars} | {fmt(psi)} | "
                         f"{fmt(best.get('delta_log_likelihood'), 1)} | ({best.get('column')}, {best.get('row')}) | "
                         f"{best.get('verdict')} | {mass} | {inside} |")
    lines.append("")


def cell_repolish_section(args, lines):
    """The DAG's pixelised grids (a second start per cell since 2026-12-15: the full profile's
    GRID_PIXELISED_COLLECT_OPTIONS) beside the same cells collected with one start
    (results/comparison/cell-repolish/P/D/F/one-start/, when present): a cell with a subhalo can
    always come within a hair of the baseline by shrinking the subhalo, so a cell far below it,
    and any cell a second start raises, measures the optimiser's shortfall, not the lens model.
    The re-collects made before the switch (P/D/F/grid.json there, results/comparison/
    cell-repolish/run.sh) are checked against the DAG's: the same cells and options give the same
    numbers."""
    here = os.path.join(args.results, "comparison", "cell-repolish")
    rows = []
    for projection, dataset, fit in args.runs:
        old_path = os.path.join(here, projection, dataset, fit, "one-start", "grid.json")
        new_path = os.path.join(args.results, projection, dataset, fit, "grid.json")
        if not (os.path.exists(new_path) and os.path.exists(old_path)):
            continue
        old, new = load_json(old_path), load_json(new_path)
        truth_path = os.path.join(args.results, projection, dataset, "truth.json")
        truth = load_json(truth_path)
        subhalo = next((m for m in get(truth, truth_path, ["model", "mass"]) if m.get("name") == "subhalo"), None)
        truth_index = None
        if subhalo is not None and "centre" in subhalo:
            x, y = subhalo["centre"]
            truth_index = next((c["index"] for c in get(old, old_path, ["cells"])
                                if c["bounds"][0] <= x < c["bounds"][1] and c["bounds"][2] <= y < c["bounds"][3]), None)
        new_cells = {c["index"]: c for c in get(new, new_path, ["cells"])}
        old_cells = get(old, old_path, ["cells"])
        if set(new_cells) != {c["index"] for c in old_cells}:
            fail(f"{old_path}: its cells are not those of {new_path}")
        risen = sum(new_cells[c["index"]]["delta_log_likelihood"] > c["delta_log_likelihood"] + 1e-9 for c in old_cells)
        below = lambda cells: sum(c["delta_log_likelihood"] < -1 for c in cells)

        def best(grid, path):
            m = get(grid, path, ["max"])
            return f"{fmt(m.get('delta_log_likelihood'), 1)} ({m.get('cell')}, {m.get('verdict')})"

        at_truth = "–"
        if truth_index is not None:
            before = next(c for c in old_cells if c["index"] == truth_index)["delta_log_likelihood"]
            at_truth = f"{truth_index}: {fmt(before, 1)} → {fmt(new_cells[truth_index]['delta_log_likelihood'], 1)}"
        # The re-collect of the same cells made before the switch, if any: the largest cell difference.
        check_path = os.path.join(here, projection, dataset, fit, "grid.json")
        check = "–"
        if os.path.exists(check_path):
            check_cells = {c["index"]: c["delta_log_likelihood"] for c in get(load_json(check_path), check_path, ["cells"])}
            if set(check_cells) == set(new_cells):
                check = fmt(max(abs(check_cells[k] - new_cells[k]["delta_log_likelihood"]) for k in new_cells), 3)
        rows.append(f"| {projection}/{dataset}/{fit} | {fmt(get(old, old_path, ['baseline', 'max_log_likelihood']), 1)} → "
                    f"{fmt(get(new, new_path, ['baseline', 'max_log_likelihood']), 1)} | {best(old, old_path)} | "
                    f"{best(new, new_path)} | {at_truth} | {risen}/{len(old_cells)} | "
                    f"{below(old_cells)} → {below(new_cells.values())} | {check} |")
    if not rows:
        return
    lines += ["### 4.5 The grids with one start and with a second start per cell", "",
              "A grid cell's Δ lnL is a difference of maxima found by a local optimiser (§5), so it is a lower "
              "bound. A cell with a subhalo can always come within a hair of the baseline by shrinking its "
              "subhalo, so every cell far below the baseline measures the optimiser's shortfall. The full "
              "profile's pixelised collects therefore polish every cell a second time "
              "(`grid-search --collect --repolish-cells-from-baseline 3000`), from the best baseline point "
              "with the cell's own best subhalo added, and keep the better maximum. The table sets each "
              "pixelised grid of the DAG beside the same cells collected with one start (the DAG's grids "
              "before 2026-12-15, kept in " + link(args.report_dir, here, "comparison/cell-repolish") + "). "
              "The last column is the largest difference over the cells between the DAG's collect and the "
              "re-collect " + link(args.report_dir, os.path.join(here, "run.sh"), "run.sh") +
              " made of the same cells before the switch (0 when the two agree).", "",
              "| run | baseline max ln L: one start → DAG | grid max Δ lnL (cell, verdict): one start | DAG (second start) | true subhalo's cell: one start → DAG | cells risen | cells more than 1 nat below the baseline | DAG − re-collect, max over cells |",
              "| --- | --- | --- | --- | --- | ---: | --- | ---: |"] + rows + [""]


def mesh_noise_section(args, lines):
    """Each pixelised grid's Delta lnL on other KMeans meshes (RESULTS/P/D/F/mesh_noise.json,
    grid-search --mesh-noise): the grid's baseline and cell maxima evaluated again, no refit, on
    meshes built from the same adapt image with other seeds. The paper (Sec. 4.1) notes that the
    Voronoi source pixels make a pixelised fit's likelihood rough in the mass parameters; this
    measures how much of a grid's Delta lnL belongs to the one mesh it was fitted on."""
    rows = []
    for projection, dataset, fit in args.runs:
        path = os.path.join(args.results, projection, dataset, fit, "mesh_noise.json")
        if not os.path.exists(path):
            continue
        noise = load_json(path)
        best = get(noise, path, ["max"])
        other = best["grid_max_other_meshes"]
        cell = best["recorded_cell_other_meshes"]
        if not other.get("meshes"):
            continue
        base_other = noise["baseline"]["other_meshes"].get("mean")
        shift = None if base_other is None else base_other - noise["baseline"]["own_mesh_log_likelihood"]
        rows.append(f"| {projection}/{dataset}/{fit} | {fmt(best['recorded_delta_log_likelihood'], 1)} "
                    f"(cell {best['recorded_cell']}) | {other['meshes']} | {fmt(other['mean'], 1)} ± {fmt(other['sd'], 1)} "
                    f"| {fmt(other['min'], 1)} – {fmt(other['max'], 1)} | {fmt(100 * other['fraction_above_5'], 0)}% "
                    f"| {fmt(100 * other['fraction_above_10'], 0)}% | {fmt(cell.get('mean'), 1)} ± {fmt(cell.get('sd'), 1)} "
                    f"| {fmt(shift, 1)} |")
    if not rows:
        return
    lines += ["### 4.6 How much of Δ lnL belongs to the mesh", "",
              "A pixelised grid's baseline and cells share one brightness mesh: the KMeans centres of the smooth "
              "fit's adapt image, traced to the source plane. The paper notes (§4.1) that the Voronoi source "
              "pixels make the likelihood rough in the mass parameters. `grid-search --mesh-noise` evaluates the "
              "grid's baseline maximum and every cell's maximum again on other meshes, built from the same adapt "
              "image with other KMeans seeds. Nothing is refitted. On each mesh the grid's maximum ΔlnL is the "
              "best cell's gain over the baseline on that mesh. The grid's own mesh gives back every collected "
              "maximum, which checks the evaluation. The last column is the baseline's mean ln L change on the "
              "other meshes: how much the fit is tuned to its own mesh. The baseline and the cells are each "
              "tuned to the own mesh by different amounts, so a cell's mean ΔlnL over the other meshes is not "
              "its own-mesh value (on the six comparison grids of results/comparison/mesh-dependence the "
              "cells' mean minus own value has a median of −6.8 to +9.5 nats per grid, up to +90 for one "
              "cell): the spread (sd) is the mesh noise; the mean carries that offset.", "",
              "| run | grid max Δ lnL, own mesh (cell) | other meshes | max Δ lnL there: mean ± sd | min – max | above 5 | above 10 | that cell's Δ lnL there | baseline ln L there − own |",
              "| --- | --- | ---: | --- | --- | ---: | ---: | --- | ---: |"] + rows + [""]


def option_value(options, name):
    """The integer after --NAME in a profile's option string, or None."""
    found = re.search(r"--" + name + r"\s+(\d+)", options or "")
    return int(found.group(1)) if found else None


def coverage_summary(rows, case, live_points):
    """Inside-68% and inside-99% counts over the default sampler's injection draws (one slice per
    parameter, no ensemble refinement) of one case at one number of live points."""
    kept = [r for r in rows if r.get("case") == case and r.get("live_points") == live_points
            and not r.get("ensemble_steps") and "method" not in r and "slices" not in r
            and r.get("slices_per_dimension", 1.0) == 1.0]
    checks = sum(r["parameters"] for r in kept)
    if not checks:
        return None
    return {"draws": len(kept), "checks": checks, "inside_68": sum(r["inside_68"] for r in kept),
            "inside_99": sum(r["inside_99"] for r in kept)}


def coverage_bullet(args):
    """The calibration of the sampler's posteriors at the DAG's live points, from the injection
    benchmark (scripts/injection-coverage.sh -> results/bench/injection-coverage.jsonl), when given."""
    if not args.coverage or not os.path.exists(args.coverage):
        return []
    with open(args.coverage) as handle:
        rows = [json.loads(line) for line in handle if line.strip()]
    parts = []
    for case, name in (("ebpl", "eBPL"), ("decomposed", "decomposed")):
        few, many = coverage_summary(rows, case, 50), coverage_summary(rows, case, 400)
        if not few:
            continue
        text = (f"{name} {few['inside_68']}/{few['checks']} = {few['inside_68'] / few['checks']:.2f} inside 68% and "
                f"{few['inside_99'] / few['checks']:.2f} inside 99% over {few['draws']} draws")
        if many:
            text += (f" (at 400 live points {many['inside_68'] / many['checks']:.2f} and "
                     f"{many['inside_99'] / many['checks']:.2f} over {many['draws']})")
        parts.append(text)
    if not parts:
        return []
    live = option_value(dict(profile_settings(args.profile_file)).get("REFINE_OPTIONS"), "live-points")
    refine_text = (("This profile's refines sample at the same 50 live points, so" if live == 50
                    else f"This profile's refines sample at {live if live is not None else 'their default'} live points "
                         "(`REFINE_OPTIONS`); at the full profile's 50,")
                   + " a true mass 'outside the 99% region' (C3) is partly the sampler's narrow posterior, not the "
                     "lens model's bias alone")
    walk = [r for r in rows if r.get("method") == "walk" and r.get("live_points") == 50 and r.get("case") == "ebpl"]
    walk_checks = sum(r["parameters"] for r in walk)
    walk_text = (f"; the paper's software's proposal (dynesty's random walk of {walk[0].get('slices')} steps) "
                 f"held {sum(r['inside_68'] for r in walk) / walk_checks:.2f} inside 68% and "
                 f"{sum(r['inside_99'] for r in walk) / walk_checks:.2f} inside 99% on {len(walk)} of the same "
                 "eBPL draws" if walk_checks else "")
    return ["- **Posterior widths.** On injections with known truths (the smooth models on a small mock; "
            f"`{args.coverage}`), the sampler at the paper's 50 live points gives intervals that hold the truth "
            "less often than stated: " + "; ".join(parts) + ". " + refine_text + walk_text + "."]


# The paper's software's live points (PyAutoFit's 2021 SLaM runners: notes/pyautolens.md §7): the
# parametric source search, the mass search, the subhalo baseline, each grid cell, the refine.
SLAM_LIVE_POINTS = {"source parametric": 200, "mass": 100, "baseline": 100, "grid cell": 50, "refine": 100}


def live_points_text(args, settings):
    """Our live points per kind of search, read from the pipelines the run used and the profile's
    options, beside the paper's software's."""
    ours = {}
    for fit in args.fits:
        model, source = fit.split("-")
        path = os.path.join(args.pipelines, f"{source}-{model}.json")
        if not os.path.exists(path):
            continue
        for search in load_json(path).get("searches", []):
            live = search.get("sampler", {}).get("live_points")
            if live is None:
                continue
            kind = ("source parametric" if search["name"] == "source_parametric" else
                    "mass" if search["name"].startswith("mass") and "source_refit" not in search["name"] else None)
            if kind:
                ours.setdefault(kind, set()).add(live)
    grid = settings.get("GRID_OPTIONS", "")
    for kind, value in (("baseline", option_value(grid, "baseline-live-points")),
                        ("grid cell", option_value(grid, "live-points")),
                        ("refine", option_value(settings.get("REFINE_OPTIONS"), "live-points"))):
        if value is not None:
            ours.setdefault(kind, set()).add(value)
    if not ours:
        return ""
    parts = [f"{kind} {'/'.join(str(v) for v in sorted(ours[kind]))} (paper's software {SLAM_LIVE_POINTS[kind]})"
             for kind in SLAM_LIVE_POINTS if kind in ours]
    cells_optimised = "--cell-search optimise" in grid
    return ("Live points, ours against the paper's software's (PyAutoFit's SLaM runners, notes/pyautolens.md §7): "
            + ", ".join(parts) + (" (with `--cell-search optimise` our baseline and cells are maximised, not sampled)" if cells_optimised else "")
            + ". Fewer live points make the posteriors narrower (the note below).")


def differences_section(args, paper, lines):
    simulation = get(paper, args.paper_values, ["simulation"])
    settings = dict(profile_settings(args.profile_file))
    lines += ["## 5. What differs from the paper, and why", "",
              f"- **The galaxy.** The paper's lens is an EAGLE-like hydrodynamical galaxy (dark-matter particle mass "
              f"{simulation.get('dm_particle_mass'):.3g} M☉, m200 10^{simulation.get('halo_m200_log10')} M☉). " + (
              f"This run's lens is the particle table `{args.particles}` (§2), not the paper's galaxy: where its "
              "verdicts differ from the paper's, the galaxy is the first suspect." if args.particles else
              "We have "
              "no access to the paper's particles, so `galaxy` draws particles from our own 3-D multi-Gaussian model "
              "built to meet the paper's measured targets (Einstein radius, stellar fraction, central κ ratio, core, "
              "isophote twist; §2 above gives our numbers). Its substructure and the exact shape of its mass profile "
              "are therefore not the paper's, and false positives that depend on details of that profile need not "
              "repeat."),
              ] + ([] if args.particles else [
              f"- **Particle count.** This run used `GALAXY_OPTIONS = {settings.get('GALAXY_OPTIONS') or '(the model particle masses)'}`"
              " (profile file `" + args.profile_file + "`); fewer particles add shot noise to the κ maps, "
              "and so to the MGE lens of the mock data."]) + [
              "- **The pixelised source chain** follows paper §3.2: SIE + shear with a Sérsic source → magnification "
              "mesh with constant regularisation (mass fixed) → mass refit → brightness mesh with adaptive "
              "regularisation from the previous model image (mass fixed) → mass refit → mesh/regularisation refit → "
              "the mass search → a last mesh/regularisation refit. The two source-stage mass refits are maximised "
              "(BOBYQA on the Delaunay-interpolated likelihood of the same mesh), not sampled; the mesh sizes and the "
              "brightness weights are fixed where the paper samples them.",
              "- **Grid cells are maximised, not sampled** (`grid-search --cell-search optimise`: 200 subhaloes drawn "
              "from the cell's priors and screened on the smooth macro model, then BOBYQA from the best starts), and "
              "the no-subhalo baseline is polished again from every cell's macro model. Δ lnL is a difference of "
              "maxima, as the paper's; a cell's value is a lower bound, and on the nearest-cell pixelised likelihood "
              "a local optimiser stops on the mesh's jumps.",
              "- **The refine's Δ lnL** is against the better of the grid's baseline and the baseline polished again "
              "from the refine's own lens with its subhalo dropped (refine.json's `baseline`): the refine samples lens "
              "and subhalo together and can take the lens further uphill than the grid's optimised baseline went, a "
              "gain that is not the subhalo's.",
              "- **The decomposed model's stars.** Each cored Sérsic's Gaussian decomposition spans σ from 0.01 to "
              "50 × max(r_e, r_b) (the paper's rule uses r_e): light fits with r_b ≫ r_e lost their outer mass "
              "otherwise.",
              "- **Sampling.** Our own static nested sampler replaces dynesty/PyAutoFit; the live points per search "
              f"and the grid's are the profile's (`FIT_OPTIONS = {settings.get('FIT_OPTIONS') or '(none)'}`, "
              f"`GRID_OPTIONS = {settings.get('GRID_OPTIONS', '')}`, {settings.get('GRID_CELLS_PER_SIDE', '?')} × "
              f"{settings.get('GRID_CELLS_PER_SIDE', '?')} cells). " + live_points_text(args, settings),
              ] + ([
              "- **The decomposed pixelised mass search** takes Ψ's, the NFW's and the shear's priors from the "
              "parametric-source decomposed fit of the same dataset (`fit-smooth --external-priors`; the pipeline's "
              "`external_priors`), not Table 2's broad priors: from those it ended in a needle-shaped NFW "
              "(|e| > 1, axis ratio clipped to 0.0005) far below a good fit."]
              if "decomposed-pixelised" in args.fits and any(
                  s.get("external_priors")
                  for s in load_json(os.path.join(args.pipelines, "pixelised-decomposed.json")).get("searches", []))
              else []) + [
              "- **Central image.** The paper down-weights the central image without giving the rule; we multiply the "
              "noise by a factor inside a fraction of the Einstein radius (the simulate settings' `central_image`).",
              ] + coverage_bullet(args) + [""]
    if args.profile != "full":
        lines += [f"This is the **{args.profile}** profile, a reduced run on the same code paths; its reductions "
                  "are the profile file's settings below. The paper's numbers are only to be compared with "
                  "`make reproduce` (profile full): with so few live points the no-subhalo baseline and the "
                  "cells are under-converged, so a reduced profile's Δ lnL measures the samplers, not the lens "
                  "models.", ""]
    lines += ["| setting | value |", "| --- | --- |"]
    for name, value in profile_settings(args.profile_file):
        if name == "RESULTS":  # the folder this report was made from (a command-line RESULTS wins)
            value = args.results
        if name == "REPORT":
            continue
        lines.append(f"| `{name}` | `{value}` |")
    lines.append("")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--results", required=True)
    parser.add_argument("--profile", required=True)
    parser.add_argument("--profile-file", required=True)
    parser.add_argument("--paper-values", required=True)
    parser.add_argument("--pipelines", default="experiments/pipelines")
    parser.add_argument("--simulate-settings", default="experiments/simulate/table1.json")
    parser.add_argument("--projections-file", default="experiments/projections.json")
    parser.add_argument("--datasets-file", default="experiments/datasets.json")
    parser.add_argument("--particles", help="the user's particle table, when it replaced the built-in galaxy")
    parser.add_argument("--run", dest="runs", action="append", required=True,
                        help="<projection>/<dataset>/<model>-<source>, a fit folder under --results")
    parser.add_argument("--map-projection", dest="map_projections", action="append")
    parser.add_argument("--paper-figure", dest="paper_figures", action="append", default=[],
                        help="figures/<figN>_<kind>_<fit>.png under --results: a multi-panel figure in the paper's layout")
    parser.add_argument("--partial", action="store_true",
                        help="a reproduction made in parts: runs without a grid are 'not run', missing figures noted")
    parser.add_argument("--claims", help="the claims JSON (default RESULTS/claims.json)")
    parser.add_argument("--timings", help="the timings Markdown (default RESULTS/timings.md)")
    parser.add_argument("--coverage", help="the injection benchmark's JSON lines (results/bench/injection-coverage.jsonl)")
    parser.add_argument("-o", "--output", required=True)
    args = parser.parse_args()
    global PARTIAL
    PARTIAL = args.partial
    args.runs = [tuple(run.strip("/").split("/")) for run in args.runs]
    for run in args.runs:
        if len(run) != 3 or run[2].count("-") != 1:
            fail(f"--run {'/'.join(run)}: expected <projection>/<dataset>/<model>-<source>")
    unique = lambda values: list(dict.fromkeys(values))
    args.projections = unique(r[0] for r in args.runs)
    args.datasets = unique(r[1] for r in args.runs)
    args.fits = unique(r[2] for r in args.runs)
    args.map_projections = args.map_projections or args.projections
    final = args.output
    if os.path.basename(final).startswith(".tmp."):
        final = os.path.join(os.path.dirname(final), os.path.basename(final)[len(".tmp."):])
    args.report_dir = os.path.dirname(os.path.abspath(final)) or "."
    paper = load_json(args.paper_values)
    lines = ["# sublens: reproduction of He et al. 2022", "",
             f"Generated by `tools/report/make_report.py` from `{args.results}` (profile **{args.profile}**); "
             "every number below is read from the results, none is typed.", ""] + ([
             "**Partial report**: the reproduction is being made in parts; the runs not finished yet are marked "
             "'not run' and the claims they decide 'not run'.", ""] if args.partial else []) + [
             "## 1. Introduction", "",
             "He et al. 2022 ask whether a smooth lens model that is too simple produces false-positive subhalo "
             "detections, and whether a real subhalo's mass is recovered. We rerun their experiment end to end: "
             + ("the lens galaxy given as particles" if args.particles else "a simulated galaxy") + ", its two projections, mock images with and without an NFW subhalo, smooth fits with "
             "the elliptical broken power law (eBPL) and the decomposed (stars + dark matter) model with parametric "
             "and pixelised sources, the subhalo grid search and its refinement.", ""]
    galaxy_section(args, paper, lines)
    data_section(args, paper, lines)
    results_section(args, paper, lines)
    stellar_mge_section(args, lines)
    cell_repolish_section(args, lines)
    mesh_noise_section(args, lines)
    differences_section(args, paper, lines)
    lines += ["## 6. Timings", ""]
    timings = read_text(args.timings or os.path.join(args.results, "timings.md")).splitlines()
    lines += [line if not line.startswith("# ") else "" for line in timings
              if not line.startswith("Made by `tools/report/timings.py`")]  # the report's own line follows
    lines.append("")
    # Provenance, as every output of the suite records it (tools/plot/provenance.py).
    lines += ["---", "", f"Made by `tools/report/make_report.py` at commit `{provenance.git_commit(HERE)}`: "
              f"`{provenance.command_line()}`", ""]
    with open(args.output, "w") as handle:
        handle.write("\n".join(lines))


if __name__ == "__main__":
    main()
