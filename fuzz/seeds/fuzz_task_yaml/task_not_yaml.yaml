tool: {diameter: 120}
starts: [1, 2
