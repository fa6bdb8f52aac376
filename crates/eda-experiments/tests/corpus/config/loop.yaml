include: loop.yaml
name: x
