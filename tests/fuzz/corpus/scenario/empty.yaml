scenario: {name: quiet}
disturbances: []
