"""Write config/foxglove/parafoil_sim.json, the Foxglove layout the README tells users to import:

    ./dev run python test/helpers/make_foxglove_layout.py

A 3D panel following base_link (through /tf) with the scene markers, plots of altitude, airspeed,
vertical speed and the toggles, and the diagnostics; the same layout serves the live view and a bag
(both carry /tf and stamped messages).

The file is in the classic layout format that the Foxglove app exports and that it, the open-source
Foxglove Studio and Lichtblick import: `configById` (each panel's config under an id `Type!suffix`),
`layout` (react-mosaic's split tree of those ids), `globalVariables`, `userNodes` and
`playbackConfig`, the keys Studio 1.48's own default and sample layouts use. Every plot series is
plotted by its header stamp (`timestampMethod: headerStamp`): a viewer otherwise stamps a message
with the last server Time it saw, which on the wire is not in frame order with the data, and the
plots jitter and a derivative spikes (docs/ros.md, "Foxglove").
"""
import json
from pathlib import Path

TARGET = Path(__file__).resolve().parents[2] / "config" / "foxglove" / "parafoil_sim.json"


def plot(title, *series):
    return {"paths": [{"value": value, "label": label, "enabled": True, "timestampMethod": "headerStamp"}
                      for value, label in series],
            "foxglovePanelTitle": title, "xAxisVal": "timestamp", "isSynced": True, "showLegend": False,
            "legendDisplay": "floating", "showXAxisLabels": True, "showYAxisLabels": True,
            "minYValue": "", "maxYValue": ""}


def layout():
    scene = {
        "foxglovePanelTitle": "canopy",
        "followTf": "base_link", "followMode": "follow-position",
        "cameraState": {"distance": 40.0, "perspective": True, "phi": 70.0, "thetaOffset": 30.0,
                        "target": [0, 0, 0], "targetOffset": [0, 0, 0], "targetOrientation": [0, 0, 0, 1],
                        "fovy": 45, "near": 0.5, "far": 5000},
        "scene": {}, "transforms": {},
        "topics": {"/markers": {"visible": True}},
        "layers": {"grid": {"layerId": "foxglove.Grid", "instanceId": "grid", "label": "ground",
                            "visible": True, "frameLocked": True, "frameId": "map", "size": 200,
                            "divisions": 20, "lineWidth": 1, "color": "#248eff",
                            "position": [0, 0, 0], "rotation": [0, 0, 0], "order": 1}},
    }
    panels = {
        "3D!canopy": scene,
        "Plot!altitude": plot("altitude above ground [m]", ("/pose.pose.position.z", "altitude")),
        "Plot!air_data": plot("air data [m/s]", ("/air_data/velocity.vector.x", "forward airspeed"),
                              ("/pose.pose.position.z.@derivative", "vertical speed (up +)")),
        "Plot!toggles": plot("toggles [0 up, 1 full brake]", ("/toggles/applied.axes[0]", "left"),
                             ("/toggles/applied.axes[1]", "right")),
        "DiagnosticSummary!node": {"foxglovePanelTitle": "diagnostics", "topicToRender": "/diagnostics",
                                   "minLevel": 0, "pinnedIds": [], "hardwareIdFilter": "", "sortByLevel": True},
    }

    def column(first, *rest):  # an even column of panels, as nested halves
        if not rest:
            return first
        return {"first": first, "second": column(*rest), "direction": "column",
                "splitPercentage": 100.0 / (len(rest) + 1)}

    return {"configById": panels,
            "layout": {"first": "3D!canopy", "direction": "row", "splitPercentage": 66.7,
                       "second": column("Plot!altitude", "Plot!air_data", "Plot!toggles", "DiagnosticSummary!node")},
            "globalVariables": {}, "userNodes": {}, "playbackConfig": {"speed": 1}}


def main():
    TARGET.parent.mkdir(parents=True, exist_ok=True)
    TARGET.write_text(json.dumps(layout(), indent=2) + "\n")
    print(f"wrote {TARGET}")


if __name__ == "__main__":
    main()
