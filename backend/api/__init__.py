"""HTTP API: pydantic models and one router per resource."""
