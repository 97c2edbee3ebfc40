"""Flying a scenario in real time: pacing, the browser cockpit, the human pilot, hardware outputs."""
