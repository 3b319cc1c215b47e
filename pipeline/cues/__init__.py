"""SpinPhase's own cues beside the paper's: the camera's rotation, the brightness profiles,
the dense flow, the gyroscope's rate per frame and the aircraft in view (pure, as ``method``)."""
