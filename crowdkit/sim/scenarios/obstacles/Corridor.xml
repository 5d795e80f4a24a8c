<?xml version="1.0" encoding="utf-8"?>
<Obstacles>
	<Obstacle>
		<Point x="-20" y="3" />
		<Point x="20" y="3" />
		<Point x="20" y="3.5" />
		<Point x="-20" y="3.5" />
	</Obstacle>
	<Obstacle>
		<Point x="-20" y="-3.5" />
		<Point x="20" y="-3.5" />
		<Point x="20" y="-3" />
		<Point x="-20" y="-3" />
	</Obstacle>
</Obstacles>
