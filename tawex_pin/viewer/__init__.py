"""3D views of the forearm-TAWEx assembly (paper Fig. 2, 10): named poses (:mod:`.poses`), the
meshcat scene, live viewer and static HTML (:mod:`.scene`), log replay (:mod:`.animation`) and
the headless-Chromium screenshots (:mod:`.browser`)."""

from .animation import animation_html, build_animation, load_log
from .poses import FIG2_POSES, POSES, Pose, outside_range, pose_theta_a, solve_pose
from .scene import (
    FILL,
    LINK_TO_BODY,
    VIEW_DIRECTION,
    MeshcatScene,
    build_poses,
    build_view,
    camera_framing,
    empty_scene_html,
    live_viewer,
    poses_html,
    scene_bounds,
    scene_points,
    view_html,
    visual_materials,
    visual_model,
)

__all__ = [
    "FIG2_POSES",
    "FILL",
    "LINK_TO_BODY",
    "POSES",
    "VIEW_DIRECTION",
    "MeshcatScene",
    "Pose",
    "animation_html",
    "build_animation",
    "build_poses",
    "build_view",
    "camera_framing",
    "empty_scene_html",
    "live_viewer",
    "load_log",
    "outside_range",
    "pose_theta_a",
    "poses_html",
    "scene_bounds",
    "scene_points",
    "solve_pose",
    "view_html",
    "visual_materials",
    "visual_model",
]
