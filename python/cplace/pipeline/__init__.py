"""The perception-planning loop and its parts that run on the robot's own data.

Everything here sees only what a real robot would: camera frames, the target mask, the table
height, the opening and the robot's own state. Nothing here may read the simulator's ground truth.
"""

from .adaptation import (
    AdaptationDecision,
    AdaptationThresholds,
    adapt_to_tracking,
    corrected_configuration,
    pose_error,
    shape_displacement,
)
from .baselines import BaselinePipeline, HandoffBaselinePipeline
from .config import (
    ExecutionConfig,
    GraspConfig,
    PipelineConfig,
    SensingConfig,
    default_planner_params,
    default_roadmap_cache,
)
from .executor import ExecutionReport, Executor
from .method import BASELINE, HANDOFF_BASELINE, METHODS, PROPOSED, Method
from .proposed import ModelSnapshot, Pipeline, PipelineResult, ProposedPipeline
from .segmentation import FrameSegmenter, Segment, SegmentationConfig
from .tracking import InHandTracker, object_frame_points, segment_points

__all__ = [
    "BASELINE",
    "HANDOFF_BASELINE",
    "METHODS",
    "PROPOSED",
    "AdaptationDecision",
    "AdaptationThresholds",
    "BaselinePipeline",
    "ExecutionConfig",
    "ExecutionReport",
    "Executor",
    "FrameSegmenter",
    "GraspConfig",
    "HandoffBaselinePipeline",
    "InHandTracker",
    "Method",
    "ModelSnapshot",
    "Pipeline",
    "PipelineConfig",
    "PipelineResult",
    "ProposedPipeline",
    "Segment",
    "SegmentationConfig",
    "SensingConfig",
    "adapt_to_tracking",
    "corrected_configuration",
    "default_planner_params",
    "default_roadmap_cache",
    "object_frame_points",
    "pose_error",
    "segment_points",
    "shape_displacement",
]
